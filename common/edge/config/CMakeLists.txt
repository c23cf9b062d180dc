# Edge: scenario files in protobuf text format <-> typed Scenario.
add_library(ffteleop_scenario_io
  scenario_io.cpp
  scenario_proto.cpp
  scenario_schema.cpp
  force_profile_csv.cpp
)
target_include_directories(ffteleop_scenario_io PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ffteleop_scenario_io
  PUBLIC ffteleop_proto protobuf::libprotobuf
  PRIVATE ffteleop_core ffteleop_warnings
)
