find_package(GTest REQUIRED)
include(GoogleTest)

# ffteleop_unit_test(NAME SOURCES... LIBS ...)
function(ffteleop_unit_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main ffteleop_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

ffteleop_unit_test(scenario_io_test SOURCES unit/scenario_io_test.cpp LIBS ffteleop_scenario_io)
ffteleop_unit_test(rbf_network_test SOURCES unit/rbf_network_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(rbf_exactness_test SOURCES unit/rbf_exactness_test.cpp
  LIBS ffteleop_core ffteleop_scenario_io)
ffteleop_unit_test(models_test SOURCES unit/models_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(backstepping_test SOURCES unit/backstepping_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(paper_scenario_test SOURCES unit/paper_scenario_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(controller_registry_test SOURCES unit/controller_registry_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(slave_system_test SOURCES unit/slave_system_test.cpp LIBS ffteleop_core)
ffteleop_unit_test(passivity_test SOURCES unit/passivity_test.cpp
  LIBS ffteleop_core ffteleop_netem_engine)
# A slave controller's own test is tests/unit/controllers/<name>_test.cpp
# (docs/controllers.md): each becomes controller_<name>_test, nothing to list here.
file(GLOB FFTELEOP_CONTROLLER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/controllers/*_test.cpp)
foreach(test_source ${FFTELEOP_CONTROLLER_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  ffteleop_unit_test(controller_${test_name} SOURCES ${test_source}
    LIBS ffteleop_core ffteleop_scenario_io)
endforeach()

if(FFTELEOP_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FFTELEOP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# End-to-end checks of the lab executable and the figure script.
add_test(NAME sim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/sim_cli_test.sh $<TARGET_FILE:ffteleop>)
set_tests_properties(sim_cli PROPERTIES LABELS integration TIMEOUT 120)
add_test(NAME plot_figures_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unit/plot_figures_smoke.sh)
set_tests_properties(plot_figures_smoke PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
add_test(NAME report_scripts_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unit/report_scripts_smoke.sh)
set_tests_properties(report_scripts_smoke PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
add_test(NAME plot_passivity_study_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/unit/plot_passivity_study_smoke.sh)
set_tests_properties(plot_passivity_study_smoke PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
add_test(NAME sim_report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/sim_report_test.sh $<TARGET_FILE:ffteleop>)
set_tests_properties(sim_report PROPERTIES LABELS integration TIMEOUT 300)

# `ffteleop report` on recordings (report.md, report.html, figures, delay
# histograms): master + slave recordings of the three controllers, written
# without DDS from the offline simulator by make_test_recordings.
add_executable(make_test_recordings integration/make_recordings.cpp)
target_link_libraries(make_test_recordings PRIVATE ffteleop_live ffteleop_warnings)
add_test(NAME recording_report
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/recording_report_test.sh
    $<TARGET_FILE:ffteleop> $<TARGET_FILE:make_test_recordings>)
set_tests_properties(recording_report PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
# `ffteleop export` (docs/view.md "Export"): the MCAP file read back by the
# official @mcap/core readers and protobufjs (tests/clients), counts from
# count_records (RecordingReader, not the export code), CSV cell by cell.
add_executable(count_records integration/count_records.cpp)
target_link_libraries(count_records PRIVATE ffteleop_record ffteleop_warnings)
add_test(NAME export COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/export_test.sh
  $<TARGET_FILE:ffteleop> $<TARGET_FILE:make_test_recordings> $<TARGET_FILE:count_records>)
set_tests_properties(export PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)

# Formatting is part of the build's contract (.clang-format at the root).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${CLANG_FORMAT})
  set_tests_properties(clang_format PROPERTIES LABELS lint WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()
# The layout's contracts (docs/architecture.md): include floors, and every
# cited document in the repository.
add_test(NAME include_floors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/include_floors.sh)
set_tests_properties(include_floors PROPERTIES LABELS lint WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME doc_citations COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/doc_citations.sh)
set_tests_properties(doc_citations PROPERTIES LABELS lint WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
ffteleop_unit_test(safety_test SOURCES unit/safety_test.cpp LIBS ffteleop_core ffteleop_rt)
ffteleop_unit_test(site_test SOURCES unit/site_test.cpp LIBS ffteleop_core ffteleop_scenario_io)
ffteleop_unit_test(site_no_alloc_test SOURCES unit/site_no_alloc_test.cpp support/alloc_counter.cpp
  LIBS ffteleop_core)


ffteleop_unit_test(recording_test SOURCES unit/recording_test.cpp LIBS ffteleop_record)
ffteleop_unit_test(proto_schema_test SOURCES unit/proto_schema_test.cpp LIBS ffteleop_record)
ffteleop_unit_test(mcap_writer_test SOURCES unit/mcap_writer_test.cpp LIBS ffteleop_lab)
ffteleop_unit_test(recording_export_test SOURCES unit/recording_export_test.cpp LIBS ffteleop_lab ffteleop_record)
ffteleop_unit_test(recording_analysis_test SOURCES unit/recording_analysis_test.cpp LIBS ffteleop_lab ffteleop_record)
ffteleop_unit_test(passivity_recording_test SOURCES unit/passivity_recording_test.cpp LIBS ffteleop_lab ffteleop_record)

# The netem impairment engine (pure): grammar, distributions, loss models.
add_subdirectory(netem)
add_subdirectory(view)


# Experiment files, sweep results store and progress text (lab).
ffteleop_unit_test(experiment_test SOURCES unit/experiment_test.cpp LIBS ffteleop_lab)
# Sweeps over a cluster: the shard rule, manifests, the merge's checks (docs/cluster.md).
ffteleop_unit_test(shard_test SOURCES unit/shard_test.cpp LIBS ffteleop_lab)
# The live status line's text and the view's ready line (lab/live).
ffteleop_unit_test(status_line_test SOURCES unit/status_line_test.cpp LIBS ffteleop_lab)
add_test(NAME sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/sweep_test.sh $<TARGET_FILE:ffteleop>)
set_tests_properties(sweep PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
# A sweep as a Slurm array job on a one-node cluster of the test's own, in a
# network namespace (root; docs/cluster.md): merged = single sweep, byte for byte.
add_test(NAME slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/slurm_test.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(slurm PROPERTIES LABELS slurm TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# The same scripts' arguments without Slurm (a stand-in ffteleop): shard, N, --jobs, --domain, refusals.
add_test(NAME slurm_scripts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/slurm_scripts_test.sh)
set_tests_properties(slurm_scripts PROPERTIES LABELS integration TIMEOUT 60 SKIP_RETURN_CODE 77)
# `ffteleop tune` (docs/tuning.md): the pure model and search, the tune
# section's located errors, and end to end (known optimum, determinism,
# resume after SIGINT, bad files).
ffteleop_unit_test(tune_model_test SOURCES unit/tune_model_test.cpp LIBS ffteleop_lab)
ffteleop_unit_test(tune_spec_test SOURCES unit/tune_spec_test.cpp LIBS ffteleop_lab)
ffteleop_unit_test(experiment_points_test SOURCES unit/experiment_points_test.cpp LIBS ffteleop_lab)
ffteleop_unit_test(tune_store_test SOURCES unit/tune_store_test.cpp LIBS ffteleop_lab)
add_test(NAME tune COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/tune_test.sh $<TARGET_FILE:ffteleop>)
set_tests_properties(tune PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120)

# stall_evidence, rerun_on_stall.sh and their tests (docs/testing.md).
add_subdirectory(support)

# Everything over DDS or with real processes (labels dds and live). Off in the
# sanitizer build, which runs only the unit and integration labels.

if(FFTELEOP_BUILD_LIVE_TESTS)
# Fast DDS on loopback: endpoints, QoS profiles, two processes. Its cases run
# through rerun_on_stall.sh too (the emulator the variable gives the targets
# made there); they keep no recordings, so a failure is never rerun.
ffteleop_rerun_on_stall_emulator(CMAKE_CROSSCOMPILING_EMULATOR 0)
add_subdirectory(dds)
unset(CMAKE_CROSSCOMPILING_EMULATOR)
add_dependencies(dds_test stall_evidence)

# Every live gtest case runs through rerun_on_stall.sh (docs/testing.md): one
# that fails while its recordings show a stall of a 1 kHz loop above 20 ms is
# run once more, and the rerun's result is the case's; any other failure fails
# at once. Each attempt has the case's former TIMEOUT; the test's TIMEOUT
# covers two attempts and a minute for the wrapper.
function(ffteleop_live_gtest target attempt_timeout_s)
  target_link_libraries(${target} PRIVATE ffteleop_stall_evidence)
  ffteleop_rerun_on_stall(${target} ${attempt_timeout_s})
  math(EXPR timeout "2 * ${attempt_timeout_s} + 60")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS live TIMEOUT ${timeout} RUN_SERIAL TRUE)
endfunction()

# Live: real ffteleop-master / ffteleop-slave processes over Fast DDS on loopback.
add_executable(live_test integration/live_test.cpp)
target_link_libraries(live_test PRIVATE ffteleop_lab ffteleop_rt GTest::gtest_main ffteleop_warnings)
target_compile_definitions(live_test PRIVATE
  FFTELEOP_SLAVE="$<TARGET_FILE:ffteleop-slave>" FFTELEOP_MASTER="$<TARGET_FILE:ffteleop-master>")
add_dependencies(live_test ffteleop-slave ffteleop-master)
ffteleop_live_gtest(live_test 400)

# Live through ffteleop-netem: master, netem and slave as three processes.
add_executable(live_netem_test integration/live_netem_test.cpp)
target_link_libraries(live_netem_test PRIVATE ffteleop_lab ffteleop_rt GTest::gtest_main ffteleop_warnings)
target_compile_definitions(live_netem_test PRIVATE
  FFTELEOP_SLAVE="$<TARGET_FILE:ffteleop-slave>" FFTELEOP_MASTER="$<TARGET_FILE:ffteleop-master>"
  FFTELEOP_NETEM="$<TARGET_FILE:ffteleop-netem>")
add_dependencies(live_netem_test ffteleop-slave ffteleop-master ffteleop-netem)
ffteleop_live_gtest(live_netem_test 400)

# The passivity layers (TDPA, wave variables) live through ffteleop-netem.
add_executable(live_passivity_test integration/live_passivity_test.cpp)
target_link_libraries(live_passivity_test PRIVATE ffteleop_lab ffteleop_rt GTest::gtest_main ffteleop_warnings)
target_compile_definitions(live_passivity_test PRIVATE
  FFTELEOP_SLAVE="$<TARGET_FILE:ffteleop-slave>" FFTELEOP_MASTER="$<TARGET_FILE:ffteleop-master>"
  FFTELEOP_NETEM="$<TARGET_FILE:ffteleop-netem>")
add_dependencies(live_passivity_test ffteleop-slave ffteleop-master ffteleop-netem)
ffteleop_live_gtest(live_passivity_test 120)

# Issue #7: process faults (kill -9, SIGSTOP, a loss burst) and bad samples, live.
foreach(name fault bad_sample)
  add_executable(${name}_test integration/${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE ffteleop_lab ffteleop_rt ffteleop_dds GTest::gtest_main ffteleop_warnings)
  target_compile_definitions(${name}_test PRIVATE
    FFTELEOP_SLAVE="$<TARGET_FILE:ffteleop-slave>" FFTELEOP_MASTER="$<TARGET_FILE:ffteleop-master>"
    FFTELEOP_NETEM="$<TARGET_FILE:ffteleop-netem>")
  add_dependencies(${name}_test ffteleop-slave ffteleop-master ffteleop-netem)
  ffteleop_live_gtest(${name}_test 300)
endforeach()

add_test(NAME sweep_live COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/sweep_live_test.sh $<TARGET_FILE:ffteleop> 64)
set_tests_properties(sweep_live PROPERTIES LABELS live TIMEOUT 300 RUN_SERIAL TRUE)
# The children of `ffteleop run` after a kill -9 of it and after a Ctrl-C.
add_test(NAME run_children COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_children_test.sh $<TARGET_FILE:ffteleop> 224)
set_tests_properties(run_children PROPERTIES LABELS live TIMEOUT 180 RUN_SERIAL TRUE)
# `ffteleop run --view 0 --mcap`: the view's URL answers while the run lasts, a
# taken port stops us before any run, run.mcap; the status line on a terminal only.
add_test(NAME run_view COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_view_test.sh $<TARGET_FILE:ffteleop> 196)
set_tests_properties(run_view PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# ffteleop-slave with a recording it cannot finish (a file size limit) or may not overwrite.
add_test(NAME recording_failure COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/recording_failure_test.sh ${CMAKE_BINARY_DIR}/bin 226)
set_tests_properties(recording_failure PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE)

# Issue #6: DDS Security on loopback, two hosts in network namespaces (root), install layout.
add_test(NAME security COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/security_test.sh
  ${CMAKE_BINARY_DIR}/bin $<TARGET_FILE:dds_access_peer> 70)
set_tests_properties(security PROPERTIES LABELS live TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
add_test(NAME two_host COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/two_host_test.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(two_host PROPERTIES LABELS live TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
add_test(NAME netem_reload COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/netem_reload_test.sh ${CMAKE_BINARY_DIR}/bin 88)
set_tests_properties(netem_reload PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE)
add_test(NAME install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/install_test.sh ${CMAKE_BINARY_DIR} 82)
set_tests_properties(install PROPERTIES LABELS live TIMEOUT 300 RUN_SERIAL TRUE)
add_subdirectory(interop)
endif()
ffteleop_unit_test(network_options_test SOURCES unit/network_options_test.cpp LIBS ffteleop_cli)
ffteleop_unit_test(bad_files_test SOURCES unit/bad_files_test.cpp LIBS ffteleop_lab ffteleop_record)
ffteleop_unit_test(network_warning_test SOURCES unit/network_warning_test.cpp LIBS ffteleop_cli)
ffteleop_unit_test(event_monitor_test SOURCES unit/event_monitor_test.cpp LIBS ffteleop_live)
# Operator sources: the model adapter, force profiles (spline, CSV), external devices.
ffteleop_unit_test(operator_source_test SOURCES unit/operator_source_test.cpp LIBS ffteleop_core ffteleop_scenario_io)
ffteleop_unit_test(operator_source_alloc_test SOURCES unit/operator_source_alloc_test.cpp support/alloc_counter.cpp LIBS ffteleop_core)
add_test(NAME operator_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/operator_cli_test.sh
  $<TARGET_FILE:ffteleop-master> $<TARGET_FILE:ffteleop>)
set_tests_properties(operator_cli PROPERTIES LABELS integration TIMEOUT 60)
if(FFTELEOP_BUILD_LIVE_TESTS)
# The stand-in haptic device (docs/operator-sources.md) and the live test of
# ffteleop-master --operator device with a real slave.
add_executable(ffteleop-standin-device support/standin_device.cpp)
target_link_libraries(ffteleop-standin-device PRIVATE ffteleop_dds ffteleop_rt ffteleop_warnings)
add_executable(operator_device_test integration/operator_device_test.cpp)
target_link_libraries(operator_device_test PRIVATE ffteleop_lab ffteleop_rt GTest::gtest_main ffteleop_warnings)
target_compile_definitions(operator_device_test PRIVATE
  FFTELEOP_SLAVE="$<TARGET_FILE:ffteleop-slave>" FFTELEOP_MASTER="$<TARGET_FILE:ffteleop-master>"
  FFTELEOP_STANDIN_DEVICE="$<TARGET_FILE:ffteleop-standin-device>")
add_dependencies(operator_device_test ffteleop-slave ffteleop-master ffteleop-standin-device)
ffteleop_live_gtest(operator_device_test 120)
endif()
if(FFTELEOP_BUILD_LIVE_TESTS)
# Real-time settings on the loop thread only (docs/realtime.md): the real
# programs with --rt --cpu 0, their threads read from /proc (root: SCHED_FIFO).
add_test(NAME rt_threads COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/rt_threads_test.sh ${CMAKE_BINARY_DIR}/bin 206)
set_tests_properties(rt_threads PROPERTIES LABELS live TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endif()
# No heap allocation on the 1 kHz path (docs/realtime.md): counting operator
# new and malloc on the calling thread (tests/support/alloc_counter.cpp).
ffteleop_unit_test(no_alloc_test SOURCES unit/no_alloc_test.cpp support/alloc_counter.cpp
  LIBS ffteleop_live ffteleop_scenario_io)
ffteleop_unit_test(notice_queue_test SOURCES unit/notice_queue_test.cpp LIBS ffteleop_live)
