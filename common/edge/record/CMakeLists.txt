# Edge: recordings of the live system (idl/recording.proto), written from the
# real-time loops through a lock-free ring and a writer thread, read back after
# a crash up to the last complete record.
find_package(Threads REQUIRED)

add_library(ffteleop_record
  recording.cpp
  record_codec.cpp
  recording_writer.cpp
  recording_reader.cpp
  proto_schema.cpp
)
target_link_libraries(ffteleop_record
  PUBLIC ffteleop_core ffteleop_proto protobuf::libprotobuf Threads::Threads
  PRIVATE ffteleop_warnings
)
