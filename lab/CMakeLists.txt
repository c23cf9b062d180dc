find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)

add_library(ffteleop_lab
  figures.cpp
  link_impairments.cpp
  live_report.cpp
  process_group.cpp
  recording_analysis.cpp
  report_command.cpp
  run_command.cpp
  metrics_json.cpp
  report.cpp
  sim_command.cpp
  trace_csv.cpp
)
target_link_libraries(ffteleop_lab
  PUBLIC ffteleop_core ffteleop_scenario_io ffteleop_cli ffteleop_record ffteleop_netem_relay
    Boost::program_options
    Boost::filesystem
  PRIVATE ffteleop_warnings)
target_compile_definitions(ffteleop_lab PRIVATE FFTELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(ffteleop main.cpp)
target_link_libraries(ffteleop PRIVATE ffteleop_lab ffteleop_warnings)

install(TARGETS ffteleop RUNTIME DESTINATION bin)
install(PROGRAMS plot_figures.py DESTINATION share/ffteleop)
