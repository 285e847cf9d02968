# datasets: one folder per public dataset: its importer (import_<name>.cpp) and its metric with
# the published baseline (metric_<name>.cpp); its configuration is configs/<name>.toml. src/
# holds what they share: the import helpers and the report dispatch (docs/architecture.md).
add_library(jt_datasets STATIC
  src/import_common.cpp
  src/dataset_metrics.cpp
  csv/import_csv.cpp
  pyshoe/import_pyshoe.cpp
  pyshoe/metric_pyshoe.cpp
  xio/import_xio.cpp
  xio/metric_xio.cpp
  broad/import_broad.cpp
  broad/metric_broad.cpp
  imutk/import_imutk.cpp
)
target_include_directories(jt_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jt_datasets PUBLIC jt_recording jt_analysis)
jt_set_warnings(jt_datasets)
