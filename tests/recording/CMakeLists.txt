# Tests of the recording library (SQLite format, reader, writer, copy, CSV export).
# SQLite is linked directly too: some tests build foreign or damaged files by hand.
find_package(SQLite3 REQUIRED)
jt_add_cpputest(NAME jt_recording_tests
  SOURCES
    recording_test_support.cpp
    test_round_trip.cpp
    test_errors.cpp
    test_copy_csv.cpp
    test_crash_safety.cpp
    test_import.cpp
    test_atomic_file.cpp
    test_packed.cpp
  LIBS jt_recording jt_datasets SQLite::SQLite3
  GROUPS RecordingRoundTrip RecordingMeta RecordingErrors RecordingCopy RecordingCsv RecordingFormatVersion1
         RecordingCrashSafety ImportFormats ImportErrors ImportSharedData
         AtomicFile RecordingPacked)
