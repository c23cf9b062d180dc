add_executable(ffteleop-master main.cpp master_options.cpp)
target_link_libraries(ffteleop-master PRIVATE ffteleop_live ffteleop_cli ffteleop_rt ffteleop_warnings)
install(TARGETS ffteleop-master RUNTIME DESTINATION bin)
