# Bare Fast DDS ping-pong (../dds_pingpong.cpp): the round-trip baseline for
# the master -> slave -> master benchmark. Not a CTest test: run it by hand,
#   dds_pingpong --role pong --domain 7 & dds_pingpong --role ping --domain 7
get_filename_component(FFTELEOP_DDS_BENCH_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
add_executable(dds_pingpong ../dds_pingpong.cpp)
target_include_directories(dds_pingpong PRIVATE ${FFTELEOP_DDS_BENCH_ROOT})
# ffteleop_dds only for default_profiles_file(); the program itself talks to
# Fast DDS directly.
target_link_libraries(dds_pingpong PRIVATE ffteleop_dds ffteleop_rt ffteleop_warnings)
