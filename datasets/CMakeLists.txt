# datasets: one folder per public dataset (its importer; its metric and published baseline in
# src/dataset_metrics.cpp; its configuration in configs/<name>.toml), plus the generic CSV
# import and what the importers share (docs/import.md, docs/architecture.md).
add_library(jt_datasets STATIC
  src/import_common.cpp
  src/dataset_metrics.cpp
  csv/import_csv.cpp
  pyshoe/import_pyshoe.cpp
  xio/import_xio.cpp
  broad/import_broad.cpp
  imutk/import_imutk.cpp
)
target_include_directories(jt_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jt_datasets PUBLIC jt_recording jt_analysis)
jt_set_warnings(jt_datasets)
