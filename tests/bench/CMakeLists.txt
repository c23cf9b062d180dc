find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE ffteleop_core benchmark::benchmark ffteleop_warnings)

# Live benchmarks (tests/bench/live_bench.sh runs them side by side).
add_executable(loop_jitter_baseline loop_jitter_baseline.cpp)
target_link_libraries(loop_jitter_baseline PRIVATE ffteleop_rt ffteleop_warnings)
add_executable(recording_jitter recording_jitter.cpp)
target_link_libraries(recording_jitter PRIVATE ffteleop_lab ffteleop_warnings)
add_subdirectory(dds)
