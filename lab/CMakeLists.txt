find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

add_library(ffteleop_lab
  figures.cpp
  metrics_json.cpp
  report.cpp
  scenario_options.cpp
  sim_command.cpp
  trace_csv.cpp
)
target_link_libraries(ffteleop_lab
  PUBLIC ffteleop_core ffteleop_scenario_io Boost::program_options
  PRIVATE ffteleop_warnings)
target_compile_definitions(ffteleop_lab PRIVATE FFTELEOP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(ffteleop main.cpp)
target_link_libraries(ffteleop PRIVATE ffteleop_lab ffteleop_warnings)

install(TARGETS ffteleop RUNTIME DESTINATION bin)
install(PROGRAMS plot_figures.py DESTINATION share/ffteleop)
