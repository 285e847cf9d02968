jt_add_cpputest(NAME jt_app_tests
  SOURCES test_config.cpp test_eval.cpp test_pipeline.cpp test_segment_summary.cpp test_calibration_file.cpp
          test_live_calibration.cpp test_dataset_metrics.cpp test_seed_vs_calibrated.cpp test_run_loop.cpp
          test_json.cpp test_use_cases.cpp test_config_limits.cpp test_jumps.cpp
  LIBS jt_app jt_host_sim
  GROUPS Config Eval Pipeline SegmentSummary CalibrationFile LiveCalibration DatasetMetrics DatasetEndToEnd
         RunLoop Json UseCases ConfigLimits CalibrationLimits Jumps
         # PlatformAgreement: 21 PyShoe runs, ~3 s here, ~2-3 min under qemu (issue 16)
         PlatformAgreement
  # DatasetTargets: 42 PyShoe runs, 20-40 s. DatasetCounterfactuals: the shipped configurations'
  # choices undone (6 runs, 5 s here, 100 s under qemu); the host pass runs both.
  LONG_GROUPS JumpsEveryTypeAndMount DatasetTargets DatasetCounterfactuals
  # SeedVsCalibrated: six simulate-filter-eval runs, 2 s here, 69 s under qemu; the float
  # filter's aarch64 arithmetic is checked by Pipeline, DatasetEndToEnd and PlatformAgreement
  NOT_EMULATED_GROUPS SeedVsCalibrated)
# COST: seconds under qemu-aarch64, where the order matters (tests/cli/CMakeLists.txt).
set_tests_properties(jt_app_tests.DatasetEndToEnd PROPERTIES COST 40)
set_tests_properties(jt_app_tests.Pipeline PROPERTIES COST 95)
set_tests_properties(jt_app_tests.PlatformAgreement PROPERTIES COST 53)
# The end-to-end dataset tests read configs/<dataset>.toml.
target_compile_definitions(jt_app_tests PRIVATE JT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The real-time thread of `jumptrack run` allocates nothing after start-up (replaced operator
# new, so a plain program rather than CppUTest): 3600 s (long) and 60 s of 1 kHz samples as fast as possible.
add_executable(jt_run_alloc_test run_alloc_test.cpp)
target_link_libraries(jt_run_alloc_test PRIVATE jt_app jt_host_sim)
jt_set_warnings(jt_run_alloc_test)
jt_test_sanitizers(jt_run_alloc_test)
add_test(NAME jt_run_alloc_test COMMAND jt_run_alloc_test 3600)  # issue 8: a 1-hour run at 1 kHz
set_tests_properties(jt_run_alloc_test PROPERTIES LABELS "long;run" COST 40)
add_test(NAME jt_run_alloc_test_short COMMAND jt_run_alloc_test 60)
set_tests_properties(jt_run_alloc_test_short PROPERTIES LABELS "unit;run")
