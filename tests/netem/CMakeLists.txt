# Unit tests of the netem impairment engine (netem/engine) and the relay's
# pure per-direction logic (netem/relay/relay_link.hpp, relay_stats).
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
  relay_link_test.cpp
  schedule_test.cpp
  spec_parser_test.cpp
  trace_replay_test.cpp
)
# relay_link_test covers the live relay's pure logic and statistics too.
target_link_libraries(netem_engine_test PRIVATE ffteleop_netem_engine ffteleop_netem_relay
  GTest::gtest_main ffteleop_warnings)
gtest_discover_tests(netem_engine_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
