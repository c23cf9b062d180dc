find_package(GTest REQUIRED)
include(GoogleTest)

# ffteleop_unit_test(NAME SOURCES... LIBS ...)
function(ffteleop_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main ffteleop_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

ffteleop_unit_test(scenario_io_test SOURCES unit/scenario_io_test.cpp LIBS ffteleop_scenario_io)
