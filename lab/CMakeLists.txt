find_package(Boost 1.74 REQUIRED COMPONENTS program_options filesystem)
find_package(Threads REQUIRED)
# NLopt for `ffteleop tune` (Debian libnlopt-cxx-dev: the C++ build, target NLopt::nlopt_cxx).
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(FFTELEOP_NLOPT NLopt::nlopt_cxx)
else()
  set(FFTELEOP_NLOPT NLopt::nlopt)
endif()

add_library(ffteleop_lab
  sweep/experiment.cpp
  report/figures.cpp
  report/html_report.cpp
  live/link_impairments.cpp
  report/live_report.cpp
  live/live_run.cpp
  live/process_group.cpp
  live/run_status.cpp
  live/status_line.cpp
  sweep/offline_runner.cpp
  sweep/progress.cpp
  sweep/row_files.cpp
  analysis/recording_analysis.cpp
  report/recording_report.cpp
  commands/report_command.cpp
  commands/run_command.cpp
  analysis/metrics_json.cpp
  report/report.cpp
  commands/sim_command.cpp
  commands/sweep_command.cpp
  report/sweep_report.cpp
  sweep/sweep_results.cpp
  sweep/shard.cpp
  sweep/sweep_merge.cpp
  analysis/trace_csv.cpp
  commands/export_command.cpp
  export/mcap_writer.cpp
  export/recording_export.cpp
  tune/tune_model.cpp
  tune/tune_search.cpp
  tune/tune_spec.cpp
  tune/tune_store.cpp
  tune/tune_run.cpp
  tune/tune_slurm.cpp
  tune/tune_report.cpp
  commands/tune_command.cpp
)
target_link_libraries(ffteleop_lab
  PUBLIC ffteleop_core ffteleop_scenario_io ffteleop_cli ffteleop_record ffteleop_netem_relay
    Boost::program_options
    Boost::filesystem
    Threads::Threads
  PRIVATE ffteleop_dds ffteleop_warnings)
# Public: the tune tests call NLopt too (tests/unit/tune_model_test.cpp).
target_link_libraries(ffteleop_lab PUBLIC ${FFTELEOP_NLOPT})
target_compile_definitions(ffteleop_lab PRIVATE FFTELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(ffteleop commands/main.cpp)
target_link_libraries(ffteleop PRIVATE ffteleop_lab ffteleop_warnings)

install(TARGETS ffteleop RUNTIME DESTINATION bin)
install(PROGRAMS scripts/plot_figures.py scripts/plot_sweep.py DESTINATION share/ffteleop)
install(PROGRAMS scripts/plot_delays.py scripts/markdown_to_html.py DESTINATION share/ffteleop)
install(PROGRAMS scripts/plot_tune.py DESTINATION share/ffteleop)
