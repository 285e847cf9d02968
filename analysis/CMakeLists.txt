# analysis: offline work that may allocate: the double-precision reference filter, the
# multi-position calibration fit, Allan deviation, evaluation against truth and segment
# summaries (docs/architecture.md). Host and board alike; never in the per-sample path.
add_library(jt_analysis STATIC
  src/ekf_reference.cpp
  src/calibration.cpp
  src/allan.cpp
  src/eval.cpp
  src/segment_summary.cpp
  src/jump_metrics.cpp
  src/json.cpp
)
target_include_directories(jt_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jt_analysis PUBLIC jt_core)
jt_set_warnings(jt_analysis)
# eval and the segment summaries read recording rows; the reference filter and the fits do not.
if(TARGET jt_recording)
  target_link_libraries(jt_analysis PUBLIC jt_recording)
endif()
