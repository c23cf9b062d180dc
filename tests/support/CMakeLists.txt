# What the live tests' verdicts rest on (docs/testing.md): stall_evidence reads
# a failed test's recordings for stalls of the 1 kHz loops, and
# rerun_on_stall.sh runs each live gtest case once more when, and only when,
# they show one.
add_library(ffteleop_stall_evidence stall_evidence.cpp)
target_link_libraries(ffteleop_stall_evidence PUBLIC ffteleop_record PRIVATE ffteleop_warnings)

add_executable(stall_evidence stall_evidence_main.cpp)
target_link_libraries(stall_evidence PRIVATE ffteleop_stall_evidence ffteleop_record ffteleop_warnings)

ffteleop_unit_test(stall_evidence_test SOURCES stall_evidence_test.cpp LIBS ffteleop_stall_evidence)

# Recordings with and without a stall, for the wrapper's own test.
add_executable(write_test_recording write_test_recording.cpp)
target_link_libraries(write_test_recording PRIVATE ffteleop_record ffteleop_warnings)

# The wrapper itself: a fake gtest case that fails once with a stall in its
# recordings (rerun, passes), fails with none (not rerun), fails twice, ...
add_test(NAME rerun_on_stall
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rerun_on_stall_test.sh ${CMAKE_CURRENT_SOURCE_DIR}/rerun_on_stall.sh
    $<TARGET_FILE:stall_evidence> $<TARGET_FILE:write_test_recording>
    ${CMAKE_CURRENT_SOURCE_DIR}/fake_live_case.sh)
set_tests_properties(rerun_on_stall PROPERTIES LABELS integration TIMEOUT 120)

# ffteleop_rerun_on_stall(TARGET ATTEMPT_TIMEOUT_S): ctest runs each case of
# the gtest executable TARGET through rerun_on_stall.sh, set as TARGET's
# CROSSCOMPILING_EMULATOR: gtest_discover_tests puts it in front of every case
# it adds, and runs it for discovery too (--gtest_list_tests passes through
# untouched). Each attempt gets its own TEST_TMPDIR under build/Testing/live-tmp
# and at most ATTEMPT_TIMEOUT_S seconds (0: no limit of its own); reruns are
# logged to build/Testing/reruns.log. Call it before gtest_discover_tests(TARGET)
# and give the tests a TIMEOUT above twice ATTEMPT_TIMEOUT_S.
function(ffteleop_rerun_on_stall_emulator out_var attempt_timeout_s)
  set(${out_var}
    ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/rerun_on_stall.sh --evidence $<TARGET_FILE:stall_evidence>
    --log ${CMAKE_BINARY_DIR}/Testing/reruns.log --tmp ${CMAKE_BINARY_DIR}/Testing/live-tmp
    --attempt-timeout ${attempt_timeout_s} --
    PARENT_SCOPE)
endfunction()
function(ffteleop_rerun_on_stall target attempt_timeout_s)
  ffteleop_rerun_on_stall_emulator(emulator ${attempt_timeout_s})
  set_property(TARGET ${target} PROPERTY CROSSCOMPILING_EMULATOR ${emulator})
  add_dependencies(${target} stall_evidence)
endfunction()
