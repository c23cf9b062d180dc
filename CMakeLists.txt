cmake_minimum_required(VERSION 3.25)
project(ffteleop VERSION 0.9.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(FFTELEOP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(FFTELEOP_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
option(FFTELEOP_BUILD_LIVE_TESTS "Build the DDS and live tests (labels dds, live)" ON)
# libFuzzer targets (tests/fuzz, tests/fuzz/run-fuzzers.sh); needs clang.
option(FFTELEOP_FUZZ "Build the libFuzzer targets, everything instrumented (clang only)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)

# Warnings are errors on our own code only (generated code is exempt).
add_library(ffteleop_warnings INTERFACE)
target_compile_options(ffteleop_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# GCC 12 at -O3 (CMAKE_BUILD_TYPE=Release) warns -Wrestrict inside libstdc++'s
# std::string operator+ (GCC bug 105651, a false positive): kept as a warning.
target_compile_options(ffteleop_warnings INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_GREATER_EQUAL:$<CXX_COMPILER_VERSION>,12>>:-Wno-error=restrict>)
# FFTELEOP_FUZZ implies FFTELEOP_SANITIZE: one clang build runs the unit and
# integration tests under ASan + UBSan and the libFuzzer targets (what
# deploy/run-tests.sh builds in build-asan-clang/).
if(FFTELEOP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FFTELEOP_FUZZ needs clang: CXX=clang++ cmake -DFFTELEOP_FUZZ=ON ...")
  endif()
  # Coverage for libFuzzer in every library but the numeric core, which no
  # fuzzer reaches (the parsers and the recording reader do not call it) and
  # whose -O3 kernels ran 3x slower with it (the sweep test went past its
  # timeout). Only the fuzz targets link the fuzzer's main (tests/fuzz); the
  # test executables get the sanitizer runtime's no-op coverage callbacks.
  add_compile_options(
    $<$<NOT:$<STREQUAL:$<TARGET_PROPERTY:NAME>,ffteleop_core>>:-fsanitize=fuzzer-no-link>)
endif()
if(FFTELEOP_SANITIZE OR FFTELEOP_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(common/version.hpp.in ${CMAKE_BINARY_DIR}/generated/ffteleop/version.hpp @ONLY)

# Every program lands in build/bin, as it will in an installed tree.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(master)
add_subdirectory(slave)
add_subdirectory(netem)
add_subdirectory(lab)
add_subdirectory(view)
add_subdirectory(deploy)

enable_testing()
add_subdirectory(tests)
