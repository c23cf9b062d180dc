# Pure core: models, controllers, metrics, simulator. No DDS, threads, clocks.
# Slave controllers are every source in core/control (a new one is its own
# files plus its entry in controller_registry.cpp); master_* files there are
# master-side and listed explicitly.
file(GLOB FFTELEOP_SLAVE_CONTROLLER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/control/*.cpp)
list(FILTER FFTELEOP_SLAVE_CONTROLLER_SOURCES EXCLUDE REGEX "/master_[^/]*$")
add_library(ffteleop_core
  core/model/environment.cpp
  core/model/operator_model.cpp
  core/model/operator_model_source.cpp
  core/model/force_profile_source.cpp
  core/model/external_device_source.cpp
  core/model/command_filter.cpp
  ${FFTELEOP_SLAVE_CONTROLLER_SOURCES}
  core/metrics/metrics.cpp
  core/metrics/claims.cpp
  core/safety/safety_supervisor.cpp
  core/safety/sample_validator.cpp
  core/sim/slave_system.cpp
  core/sim/simulator.cpp
  core/site/slave_site.cpp
  core/site/master_site.cpp
  core/link/link_layers.cpp
  core/link/tdpa.cpp
  core/link/wave.cpp
  core/master/master_controller.cpp
)
target_include_directories(ffteleop_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ffteleop_core PUBLIC Eigen3::Eigen PRIVATE ffteleop_warnings)
# The control path is small dense loops over fixed lattices: -O3 lets GCC unroll
# and vectorise them (about 2x per step, see tests/bench/sim_bench).
target_compile_options(ffteleop_core PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

# Edge: scenario files in protobuf text format <-> typed Scenario.
add_subdirectory(edge/config)

# Edges: real-time loop helpers, and the command-line options all programs share.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Threads REQUIRED)
add_library(ffteleop_rt edge/rt/realtime.cpp edge/rt/stream_id.cpp)
target_include_directories(ffteleop_rt PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ffteleop_rt PUBLIC Threads::Threads PRIVATE ffteleop_warnings)

add_library(ffteleop_cli edge/cli/scenario_options.cpp edge/cli/program_options.cpp edge/cli/network_cli.cpp)
target_link_libraries(ffteleop_cli
  PUBLIC ffteleop_scenario_io ffteleop_rt ffteleop_dds_options Boost::program_options
  PRIVATE ffteleop_warnings)

# Edges: DDS endpoints and crash-tolerant recordings.
add_subdirectory(edge/dds)
add_subdirectory(edge/record)

# What the live programs share on top of the edges: event monitoring, headers.
add_library(ffteleop_live edge/live/event_monitor.cpp edge/live/recording_header.cpp
  edge/live/notice_queue.cpp edge/live/loop_program.cpp)
target_link_libraries(ffteleop_live
  PUBLIC ffteleop_dds ffteleop_record ffteleop_scenario_io ffteleop_core ffteleop_cli ffteleop_rt
  PRIVATE ffteleop_warnings)
