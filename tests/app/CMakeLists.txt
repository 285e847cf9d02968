jt_add_cpputest(NAME jt_app_tests
  SOURCES test_config.cpp test_eval.cpp test_pipeline.cpp test_segment_summary.cpp test_calibration_file.cpp
          test_live_calibration.cpp test_dataset_metrics.cpp test_seed_vs_calibrated.cpp
  LIBS jt_app jt_host_sim
  GROUPS Config Eval Pipeline SegmentSummary CalibrationFile LiveCalibration DatasetMetrics DatasetEndToEnd
         SeedVsCalibrated DatasetTargets)
# The end-to-end dataset tests read configs/<dataset>.toml.
target_compile_definitions(jt_app_tests PRIVATE JT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
