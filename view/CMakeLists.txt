# ffteleop-view (docs/view.md): DDS readers -> channels -> the Foxglove
# WebSocket + HTTP server of server/, and the web page of web/.
add_subdirectory(server)

find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
include(GNUInstallDirs)

# Pure logic (channel names and schemas, delays, options, the stats JSON):
# tested without DDS or a server.
add_library(ffteleop_view_logic STATIC
  batch_builder.cpp channels.cpp link_delay.cpp netem_stats.cpp view_options.cpp stats_json.cpp)
target_include_directories(ffteleop_view_logic PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ffteleop_view_logic
  PUBLIC ffteleop_core ffteleop_record ffteleop_proto ffteleop_cli ffteleop_dds_options
    Boost::program_options Boost::headers
  PRIVATE ffteleop_warnings)

add_executable(ffteleop-view main.cpp dds_sources.cpp)
target_link_libraries(ffteleop-view PRIVATE
  ffteleop_view_logic ffteleop_view_server ffteleop_dds ffteleop_live ffteleop_rt ffteleop_warnings)
install(TARGETS ffteleop-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The web page: view/web's own files and uPlot from npm (view/web/package.json,
# installed by deploy/install-deps.sh), copied at build time to
# build/share/ffteleop/web, where ffteleop-view looks by default
# (<exe dir>/../share/ffteleop/web), and installed to share/ffteleop/web.
set(FFTELEOP_UPLOT_DIST ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/uplot/dist)
foreach(vendor_file uPlot.iife.min.js uPlot.min.css)
  if(NOT EXISTS ${FFTELEOP_UPLOT_DIST}/${vendor_file})
    message(FATAL_ERROR "${FFTELEOP_UPLOT_DIST}/${vendor_file} is missing: run "
      "deploy/install-deps.sh (it runs `npm ci` in view/web) before configuring")
  endif()
endforeach()
file(GLOB FFTELEOP_WEB_FILES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/*.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/*.css)
set(FFTELEOP_WEB_OUT ${CMAKE_BINARY_DIR}/share/ffteleop/web)
set(FFTELEOP_WEB_OUTPUTS)
# ffteleop_web_copy(SOURCE DESTINATION_RELATIVE_PATH)
function(ffteleop_web_copy source relative)
  add_custom_command(OUTPUT ${FFTELEOP_WEB_OUT}/${relative}
    COMMAND ${CMAKE_COMMAND} -E copy ${source} ${FFTELEOP_WEB_OUT}/${relative}
    DEPENDS ${source}
    COMMENT "web: ${relative}" VERBATIM)
  set(FFTELEOP_WEB_OUTPUTS ${FFTELEOP_WEB_OUTPUTS} ${FFTELEOP_WEB_OUT}/${relative} PARENT_SCOPE)
endfunction()
foreach(web_file ${FFTELEOP_WEB_FILES})
  get_filename_component(web_name ${web_file} NAME)
  ffteleop_web_copy(${web_file} ${web_name})
endforeach()
ffteleop_web_copy(${FFTELEOP_UPLOT_DIST}/uPlot.iife.min.js vendor/uPlot.iife.min.js)
ffteleop_web_copy(${FFTELEOP_UPLOT_DIST}/uPlot.min.css vendor/uPlot.min.css)
add_custom_target(ffteleop_view_web ALL DEPENDS ${FFTELEOP_WEB_OUTPUTS})
add_dependencies(ffteleop-view ffteleop_view_web)

install(FILES ${FFTELEOP_WEB_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/ffteleop/web)
install(FILES ${FFTELEOP_UPLOT_DIST}/uPlot.iife.min.js ${FFTELEOP_UPLOT_DIST}/uPlot.min.css
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ffteleop/web/vendor)
