# recording: the SQLite recording format (docs/recording-format.md).
# Uses core's sample, truth and state-layout types (jt_core).
find_package(SQLite3 REQUIRED)

add_library(jt_recording STATIC
  src/schema.cpp
  src/sqlite_util.cpp
  src/writer.cpp
  src/reader.cpp
  src/csv_export.cpp
  src/atomic_file.cpp
)
target_include_directories(jt_recording
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jt_recording PUBLIC jt_core PRIVATE SQLite::SQLite3)
target_compile_definitions(jt_recording PRIVATE JT_SOFTWARE_VERSION="${PROJECT_VERSION}")
jt_set_warnings(jt_recording)
