find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)
find_package(Threads REQUIRED)

add_library(ffteleop_lab
  experiment.cpp
  figures.cpp
  html_report.cpp
  link_impairments.cpp
  live_report.cpp
  live_run.cpp
  process_group.cpp
  progress.cpp
  recording_analysis.cpp
  recording_report.cpp
  report_command.cpp
  run_command.cpp
  metrics_json.cpp
  report.cpp
  sim_command.cpp
  sweep_command.cpp
  sweep_report.cpp
  sweep_results.cpp
  trace_csv.cpp
)
target_link_libraries(ffteleop_lab
  PUBLIC ffteleop_core ffteleop_scenario_io ffteleop_cli ffteleop_record ffteleop_netem_relay
    Boost::program_options
    Boost::filesystem
    Threads::Threads
  PRIVATE ffteleop_warnings)
target_compile_definitions(ffteleop_lab PRIVATE FFTELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(ffteleop main.cpp)
target_link_libraries(ffteleop PRIVATE ffteleop_lab ffteleop_warnings)

install(TARGETS ffteleop RUNTIME DESTINATION bin)
install(PROGRAMS plot_figures.py plot_sweep.py DESTINATION share/ffteleop)
install(PROGRAMS plot_delays.py markdown_to_html.py DESTINATION share/ffteleop)
