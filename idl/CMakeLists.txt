# Protobuf messages: scenario configuration, recordings, netem's config and
# experiments. To add a message file, append it to FFTELEOP_PROTOS.
set(FFTELEOP_PROTOS
  scenario.proto
  recording.proto
  netem.proto
  experiment.proto
  view.proto
)

# Generated into <build>/generated/idl so that code includes "idl/<name>.pb.h";
# .proto files import each other by bare name (e.g. import "scenario.proto").
set(FFTELEOP_PROTO_OUT_DIR ${CMAKE_BINARY_DIR}/generated/idl)
file(MAKE_DIRECTORY ${FFTELEOP_PROTO_OUT_DIR})

add_library(ffteleop_proto STATIC ${FFTELEOP_PROTOS})
protobuf_generate(TARGET ffteleop_proto LANGUAGE cpp PROTOC_OUT_DIR ${FFTELEOP_PROTO_OUT_DIR})
# SYSTEM: generated headers are not held to our -Werror warnings.
target_include_directories(ffteleop_proto SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ffteleop_proto PUBLIC protobuf::libprotobuf)

# DDS types (fastddsgen on ffteleop.idl): target ffteleop_dds_types.
add_subdirectory(dds)
