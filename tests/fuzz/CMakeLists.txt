# libFuzzer targets (FFTELEOP_FUZZ, clang): run by tests/fuzz/run-fuzzers.sh
# with the seed corpus in tests/fuzz/corpus/<target>.
foreach(target netem_spec config recording)
  add_executable(${target}_fuzz ${target}_fuzz.cpp)
  target_include_directories(${target}_fuzz PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(netem_spec_fuzz PRIVATE ffteleop_netem_engine)
target_link_libraries(config_fuzz PRIVATE ffteleop_lab ffteleop_scenario_io ffteleop_netem_relay)
target_link_libraries(recording_fuzz PRIVATE ffteleop_record)
