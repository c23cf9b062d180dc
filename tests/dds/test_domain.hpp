// A DDS domain id that no other test process on this machine is using, so
// that parallel CTest runs never see each other's samples.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace ffteleop::dds::testing {

// Claims a domain in [0, kDomains) by binding an abstract-namespace Unix
// socket named after it: the kernel makes the name exclusive and frees it
// when the process exits, even on kill -9, and no file is left behind. The
// search starts at a PID-derived domain so claims rarely contend.
class TestDomain {
 public:
  static constexpr int kDomains = 200;

  TestDomain() {
    const int start = static_cast<int>(getpid() % kDomains);
    for (int i = 0; i < kDomains; ++i) {
      const int domain = (start + i) % kDomains;
      const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      if (fd < 0) break;
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      // sun_path[0] == '\0': abstract namespace.
      const int len = std::snprintf(addr.sun_path + 1, sizeof(addr.sun_path) - 1,
                                    "ffteleop-test-dds-domain-%d", domain);
      const auto size = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + len);
      if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), size) == 0) {
        fd_ = fd;
        id_ = domain;
        return;
      }
      close(fd);
    }
    throw std::runtime_error("no free DDS test domain");
  }
  ~TestDomain() { close(fd_); }
  TestDomain(const TestDomain&) = delete;
  TestDomain& operator=(const TestDomain&) = delete;

  int id() const { return id_; }

 private:
  int fd_ = -1;
  int id_ = -1;
};

}  // namespace ffteleop::dds::testing
