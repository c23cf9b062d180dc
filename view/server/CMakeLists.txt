# The view's server: HTTP + Foxglove WebSocket on one port (docs/view.md, "Server").
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
add_library(ffteleop_view_server STATIC foxglove_server.cpp json.cpp)
target_include_directories(ffteleop_view_server PUBLIC ${CMAKE_SOURCE_DIR}
  PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ffteleop_view_server PUBLIC Boost::headers Threads::Threads
  PRIVATE ffteleop_warnings)
