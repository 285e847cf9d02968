# Google Benchmark binaries (not timed tests). See docs/performance.md.
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE jt_core jt_analysis benchmark::benchmark)
jt_set_warnings(bench_core)
if(JT_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_recording.cpp)
  add_executable(bench_recording bench_recording.cpp)
  target_link_libraries(bench_recording PRIVATE jt_recording benchmark::benchmark)
  jt_set_warnings(bench_recording)
endif()
