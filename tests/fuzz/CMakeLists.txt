# libFuzzer targets (FFTELEOP_FUZZ, clang), seeded from tests/fuzz/corpus/<target>:
# run by the CTest tests below and, for long runs, by tests/fuzz/run-fuzzers.sh.
foreach(target netem_spec config recording)
  add_executable(${target}_fuzz ${target}_fuzz.cpp)
  target_include_directories(${target}_fuzz PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(netem_spec_fuzz PRIVATE ffteleop_netem_engine)
target_link_libraries(config_fuzz PRIVATE ffteleop_lab ffteleop_scenario_io ffteleop_netem_relay)
target_link_libraries(recording_fuzz PRIVATE ffteleop_record)

# CTest: each target fuzzed for FFTELEOP_FUZZ_SECONDS from a fresh copy of its
# seeds in <build>/tests/fuzz/ci/<target> (corpus/, artifacts/, fuzz.log);
# fails on any crash, leak, sanitizer report or per-input timeout. CI runs
# them with the unit and integration tests (deploy/run-tests.sh).
set(FFTELEOP_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz_* CTest test fuzzes its target")
math(EXPR fuzz_test_timeout "${FFTELEOP_FUZZ_SECONDS} + 120")
foreach(target netem_spec config recording)
  add_test(NAME fuzz_${target}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz-target.sh --fresh $<TARGET_FILE:${target}_fuzz>
      ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} ${CMAKE_CURRENT_BINARY_DIR}/ci/${target}
      ${FFTELEOP_FUZZ_SECONDS})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT ${fuzz_test_timeout})
endforeach()
