# ffteleop-view (docs/view.md, "Tests").
if(NOT TARGET GTest::gtest_main)
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# The server against Beast clients in the test process, on loopback, port 0:
# the protocol and HTTP cases are unit tests; the load cases (a client that
# never reads, 100 clients, 1,000 connect/leave cycles) are integration ones.
add_executable(foxglove_server_test foxglove_server_test.cpp)
target_link_libraries(foxglove_server_test PRIVATE ffteleop_view_server GTest::gtest_main
  ffteleop_warnings)
gtest_discover_tests(foxglove_server_test DISCOVERY_TIMEOUT 60
  TEST_FILTER "-FoxgloveServerLoad.*" PROPERTIES LABELS unit TIMEOUT 60)
gtest_discover_tests(foxglove_server_test DISCOVERY_TIMEOUT 60
  TEST_FILTER "FoxgloveServerLoad.*" PROPERTIES LABELS integration TIMEOUT 120)

# ffteleop-view's own logic (channels, schemas, /link delays, options), its
# command line (no master or slave; DDS on loopback, domains 214-215), and a
# live smoke: slave, netem, master and the view on domains 216-217 with a
# minimal WebSocket client (view_smoke_client.mjs, the ws package of
# tests/clients).
ffteleop_unit_test(view_logic_test SOURCES view_logic_test.cpp LIBS ffteleop_view_logic)
add_test(NAME view_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view_cli_test.sh ${CMAKE_BINARY_DIR}/bin 214)
set_tests_properties(view_cli PROPERTIES LABELS integration TIMEOUT 120 RUN_SERIAL TRUE)
# Under ASan, Fast DDS 2.9.1 itself trips new-delete-type-mismatch when a
# reader is deleted (see tests/dds/CMakeLists.txt): that one check is off.
if(FFTELEOP_SANITIZE OR FFTELEOP_FUZZ)
  set_tests_properties(view_cli PROPERTIES ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()
if(FFTELEOP_BUILD_LIVE_TESTS)
  add_test(NAME view_live_smoke
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view_live_smoke_test.sh ${CMAKE_BINARY_DIR}/bin 216)
  set_tests_properties(view_live_smoke PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
endif()

# The page's protobuf decoder against protobufjs, and real clients in a live
# run through ffteleop-netem: the official Foxglove WebSocket client (domains
# 218-219) and the page in headless Chromium (domains 220-221); skipped (77)
# without node, tests/clients/node_modules or Chromium (deploy/install-deps.sh).
add_test(NAME protobuf_decode COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/protobuf_decode_test.sh)
set_tests_properties(protobuf_decode PROPERTIES LABELS unit TIMEOUT 60 SKIP_RETURN_CODE 77)
# Both run through rerun_on_stall.sh (docs/testing.md, "Live verdicts"): a
# failure while the run's recordings show a stall of a 1 kHz loop (a starved
# machine: the browser's redraw rate falls with it) is run once more.
if(FFTELEOP_BUILD_LIVE_TESTS)
  set(view_rerun ${CMAKE_SOURCE_DIR}/tests/support/rerun_on_stall.sh
    --evidence $<TARGET_FILE:stall_evidence> --log ${CMAKE_BINARY_DIR}/Testing/reruns.log
    --tmp ${CMAKE_BINARY_DIR}/Testing/live-tmp --attempt-timeout 150 --)
  add_test(NAME view_foxglove_client
    COMMAND ${view_rerun} ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_client_test.sh ${CMAKE_BINARY_DIR}/bin 218)
  set_tests_properties(view_foxglove_client PROPERTIES LABELS live TIMEOUT 360 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
  add_test(NAME view_browser
    COMMAND ${view_rerun} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh ${CMAKE_BINARY_DIR}/bin 220)
  set_tests_properties(view_browser PROPERTIES LABELS live TIMEOUT 360 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
endif()

# Bad clients (tests/clients/bad_clients.mjs) against the view during a live
# run of master and slave --rt on domain 222: the view survives with bounded
# memory and the slave's recording shows its loop unaffected.
if(FFTELEOP_BUILD_LIVE_TESTS)
  add_test(NAME view_bad_clients
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_clients_live_test.sh ${CMAKE_BINARY_DIR}/bin
      $<TARGET_FILE:stall_evidence> 222)
  set_tests_properties(view_bad_clients PROPERTIES LABELS live TIMEOUT 240 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77)
endif()
