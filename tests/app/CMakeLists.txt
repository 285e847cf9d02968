jt_add_cpputest(NAME jt_app_tests
  SOURCES test_config.cpp test_eval.cpp test_pipeline.cpp test_segment_summary.cpp test_dataset_metrics.cpp
  LIBS jt_app jt_host_sim
  GROUPS Config Eval Pipeline SegmentSummary DatasetMetrics DatasetEndToEnd)
# The end-to-end dataset tests read configs/<dataset>.toml.
target_compile_definitions(jt_app_tests PRIVATE JT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
