# Unit tests of the netem impairment engine (netem/engine).
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

add_executable(netem_engine_test
  delay_histogram_test.cpp
  distributions_test.cpp
  impairment_engine_test.cpp
  loss_models_test.cpp
  netem_channel_test.cpp
  schedule_test.cpp
  spec_parser_test.cpp
  trace_replay_test.cpp
)
target_link_libraries(netem_engine_test PRIVATE ffteleop_netem_engine GTest::gtest_main ffteleop_warnings)
gtest_discover_tests(netem_engine_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
