# recording: the SQLite recording format (docs/recording-format.md).
# Depends on the core *headers* only (state layout, truth types), not on jt_core's code.
find_package(SQLite3 REQUIRED)

add_library(jt_recording STATIC
  src/schema.cpp
  src/sqlite_util.cpp
  src/writer.cpp
  src/reader.cpp
  src/csv_export.cpp
  src/import_common.cpp
  src/import_pyshoe.cpp
  src/import_xio.cpp
  src/import_broad.cpp
  src/import_csv.cpp
  src/import_imutk.cpp
)
target_include_directories(jt_recording
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/core/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jt_recording PUBLIC jt_hal PRIVATE SQLite::SQLite3)
target_compile_definitions(jt_recording PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jt_recording)
