// Counts the heap allocations the CALLING THREAD makes while a counter is
// alive: global operator new/new[] (every form) and malloc, calloc, realloc,
// posix_memalign, aligned_alloc and memalign (Eigen allocates with malloc) are
// replaced, in the test executable that links alloc_counter.cpp, by versions
// that count and forward to glibc. Other threads (Fast DDS's, a recorder's)
// are never counted. Not available under a sanitizer, which owns malloc:
// available() is false there and the counts stay 0.
#pragma once

#include <cstdint>

namespace ffteleop::testing {

class AllocationCounter {
 public:
  AllocationCounter();   // starts counting on this thread
  ~AllocationCounter();  // stops
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  std::int64_t count() const;  // allocations on this thread since construction
  static bool available();     // false under a sanitizer (nothing is counted)
};

}  // namespace ffteleop::testing
