add_executable(ffteleop-slave main.cpp slave_options.cpp)
target_link_libraries(ffteleop-slave PRIVATE ffteleop_live ffteleop_cli ffteleop_rt ffteleop_warnings)
install(TARGETS ffteleop-slave RUNTIME DESTINATION bin)
