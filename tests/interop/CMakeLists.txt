# Interop (issue #7 item 6): a Cyclone DDS master, on types that Cyclone's idlc
# generates from our own idl/ffteleop.idl, drives a real ffteleop-slave. Proves
# the wire contract is standard DDS, not Fast-DDS-only. Needs Debian
# cyclonedds-dev and cyclonedds-tools (idlc), which deploy/install-deps.sh installs.
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(WARNING "Cyclone DDS not found (apt-get install cyclonedds-dev cyclonedds-tools): "
    "test cyclone_interop is not built")
  return()
endif()

# idlc's C output needs a C compiler; the project itself is C++ only.
enable_language(C)

# Final extensibility pinned: fastddsgen 2.x's default too (plain XCDR1, no
# headers), and idlc warns that its own default may become appendable.
idlc_generate(TARGET ffteleop_cyclone_idl FILES ${PROJECT_SOURCE_DIR}/idl/ffteleop.idl
  DEFAULT_EXTENSIBILITY final)

# The generated code in a library of its own, outside our -Werror warnings
# (SYSTEM include: same for its header). PRIVATE so that its sources are
# compiled once, here, not again in every user.
add_library(ffteleop_cyclone_types STATIC)
target_link_libraries(ffteleop_cyclone_types PRIVATE ffteleop_cyclone_idl
  PUBLIC CycloneDDS::ddsc)
target_include_directories(ffteleop_cyclone_types SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

add_executable(cyclone_master cyclone_master.c)
set_target_properties(cyclone_master PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_link_libraries(cyclone_master PRIVATE ffteleop_cyclone_types m ffteleop_warnings)
# The test runs these from the same bin directory.
add_dependencies(cyclone_master ffteleop-slave ffteleop)

add_test(NAME cyclone_interop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_interop_test.sh
    ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE:cyclone_master> 76)
set_tests_properties(cyclone_interop PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE)
