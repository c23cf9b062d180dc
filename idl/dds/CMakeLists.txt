# DDS types of the live system: fastddsgen runs at build time on
# idl/ffteleop.idl and writes into the build tree (nothing generated is checked
# in). Code includes "idl/dds/ffteleopPubSubTypes.h", mirroring the protobuf
# convention ("idl/<name>.pb.h").
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(FFTELEOP_IDL ${CMAKE_CURRENT_SOURCE_DIR}/../ffteleop.idl)
set(FFTELEOP_IDL_OUT_DIR ${CMAKE_BINARY_DIR}/generated/idl/dds)
set(FFTELEOP_IDL_OUTPUTS
  ${FFTELEOP_IDL_OUT_DIR}/ffteleop.h
  ${FFTELEOP_IDL_OUT_DIR}/ffteleop.cxx
  ${FFTELEOP_IDL_OUT_DIR}/ffteleopPubSubTypes.h
  ${FFTELEOP_IDL_OUT_DIR}/ffteleopPubSubTypes.cxx
)

# -replace: without it fastddsgen silently keeps stale files from an older IDL.
# No -typeros2: the type names must stay "ffteleop::msg::..." (docs/interfaces.md).
add_custom_command(
  OUTPUT ${FFTELEOP_IDL_OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FFTELEOP_IDL_OUT_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${FFTELEOP_IDL_OUT_DIR} ${FFTELEOP_IDL}
  DEPENDS ${FFTELEOP_IDL}
  COMMENT "fastddsgen ffteleop.idl"
  VERBATIM
)

add_library(ffteleop_dds_types STATIC ${FFTELEOP_IDL_OUTPUTS})
# SYSTEM: generated headers are not held to our -Werror warnings (and the
# sources never see ffteleop_warnings).
target_include_directories(ffteleop_dds_types SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ffteleop_dds_types PUBLIC fastrtps fastcdr)
