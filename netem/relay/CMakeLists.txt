# ffteleop-netem, the live relay: pure per-direction logic (relay_link.hpp) on
# the engine, config and statistics edges, and the Asio/DDS executable.
add_library(ffteleop_netem_relay STATIC relay_config.cpp relay_stats.cpp)
target_include_directories(ffteleop_netem_relay PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ffteleop_netem_relay
  PUBLIC ffteleop_netem_engine ffteleop_scenario_io ffteleop_proto
  PRIVATE ffteleop_warnings)

add_executable(ffteleop-netem main.cpp)
target_link_libraries(ffteleop-netem PRIVATE
  ffteleop_netem_relay ffteleop_live ffteleop_dds ffteleop_rt ffteleop_cli ffteleop_warnings)
install(TARGETS ffteleop-netem RUNTIME DESTINATION bin)
