# The netem impairment engine: tc-netem's grammar and per-sample decisions, pure
# C++ (no clocks, threads, DDS; I/O only in trace_replay.cpp's loader), for the
# offline simulator (netem_channel.hpp) and the live relay alike.
add_library(ffteleop_netem_engine STATIC
  delay_histogram.cpp
  distributions.cpp
  impairment_engine.cpp
  impairment_spec.cpp
  loss_models.cpp
  schedule.cpp
  spec_error.cpp
  spec_parser.cpp
  spec_words.cpp
  trace_replay.cpp
)
target_include_directories(ffteleop_netem_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_features(ffteleop_netem_engine PUBLIC cxx_std_20)
target_link_libraries(ffteleop_netem_engine PRIVATE ffteleop_warnings)
