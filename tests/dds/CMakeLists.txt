# DDS tests: real Fast DDS on loopback, each test process on its own domain.
find_package(GTest REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
include(GoogleTest)

get_filename_component(FFTELEOP_DDS_TEST_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# The second process of the two-process tests.
add_executable(dds_test_peer dds_test_peer.cpp)
target_include_directories(dds_test_peer PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
target_link_libraries(dds_test_peer PRIVATE ffteleop_dds ffteleop_warnings)

add_executable(dds_test dds_test.cpp)
target_include_directories(dds_test PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
# fastrtps directly too: the profile tests read QoS through Fast DDS's own API.
target_link_libraries(dds_test PRIVATE ffteleop_dds fastrtps GTest::gtest_main ffteleop_warnings)
target_compile_definitions(dds_test PRIVATE DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>")
add_dependencies(dds_test dds_test_peer)
# Under ASan, Fast DDS 2.9.1 itself trips new-delete-type-mismatch when a
# participant is deleted (allocated by its StatisticsReaderImpl, freed in
# ~RTPSReader): a bug inside libfastrtps, not ours, so that one check is off.
set(FFTELEOP_DDS_TEST_ENV "")
if(FFTELEOP_SANITIZE)
  set(FFTELEOP_DDS_TEST_ENV "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()
gtest_discover_tests(dds_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS dds TIMEOUT 120 ENVIRONMENT "${FFTELEOP_DDS_TEST_ENV}")

# A would-be operator for the DDS Security tests (tests/integration/security_test.sh).
add_executable(dds_access_peer dds_access_peer.cpp)
target_include_directories(dds_access_peer PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
target_link_libraries(dds_access_peer PRIVATE ffteleop_dds ffteleop_warnings)

# No allocation on the calling thread in write() and take() (docs/realtime.md).
add_executable(no_alloc_dds_test no_alloc_dds_test.cpp ../support/alloc_counter.cpp)
target_include_directories(no_alloc_dds_test PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
target_link_libraries(no_alloc_dds_test PRIVATE ffteleop_dds GTest::gtest_main ffteleop_warnings)
gtest_discover_tests(no_alloc_dds_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds TIMEOUT 120)

# ffteleop/netem_stats: profiles, conversions, round trip, a late reader.
add_executable(netem_stats_dds_test netem_stats_dds_test.cpp)
target_include_directories(netem_stats_dds_test PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
target_link_libraries(netem_stats_dds_test PRIVATE ffteleop_dds fastrtps GTest::gtest_main ffteleop_warnings)
gtest_discover_tests(netem_stats_dds_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS dds TIMEOUT 120 ENVIRONMENT "${FFTELEOP_DDS_TEST_ENV}")

# ffteleop-netem publishing ffteleop/netem_stats, against its --stats-json (about 8 s).
add_executable(netem_stats_live_test netem_stats_live_test.cpp)
target_include_directories(netem_stats_live_test PRIVATE ${FFTELEOP_DDS_TEST_ROOT})
target_link_libraries(netem_stats_live_test PRIVATE ffteleop_dds GTest::gtest_main ffteleop_warnings)
target_compile_definitions(netem_stats_live_test PRIVATE FFTELEOP_NETEM="$<TARGET_FILE:ffteleop-netem>")
add_dependencies(netem_stats_live_test ffteleop-netem)
gtest_discover_tests(netem_stats_live_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS live TIMEOUT 60 RUN_SERIAL TRUE ENVIRONMENT "${FFTELEOP_DDS_TEST_ENV}")
