find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE ffteleop_core benchmark::benchmark ffteleop_warnings)
