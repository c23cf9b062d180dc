# Edge: the DDS transport of the live system (Fast DDS). The core never sees it.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)

# How participants reach each other (plain data, no Fast DDS): shared by the
# command-line parsing and the participant.
add_library(ffteleop_dds_options network_options.cpp)
get_filename_component(FFTELEOP_DDS_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
target_include_directories(ffteleop_dds_options PUBLIC ${FFTELEOP_DDS_SOURCE_ROOT})
target_link_libraries(ffteleop_dds_options PRIVATE ffteleop_warnings)

add_library(ffteleop_dds
  participant.cpp
  endpoints.cpp
  conversions.cpp
)
target_include_directories(ffteleop_dds PUBLIC ${FFTELEOP_DDS_SOURCE_ROOT})
target_link_libraries(ffteleop_dds
  PUBLIC ffteleop_dds_types ffteleop_dds_options fastrtps fastcdr ffteleop_core
  PRIVATE ffteleop_warnings
)
# Last resort for default_profiles_file(): the profiles in the source tree,
# so that build-tree executables and tests work without installing.
target_compile_definitions(ffteleop_dds PRIVATE FFTELEOP_SOURCE_DIR="${FFTELEOP_DDS_SOURCE_ROOT}")

# An installed tree finds its profiles at <prefix>/share/ffteleop/dds.
install(FILES ${FFTELEOP_DDS_SOURCE_ROOT}/deploy/dds/ffteleop_profiles.xml
  DESTINATION share/ffteleop/dds)
