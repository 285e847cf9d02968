# Offline experiment tools (not installed on the board).
add_executable(jt_reference_filter reference_filter.cpp)
target_link_libraries(jt_reference_filter PRIVATE jt_app)
jt_set_warnings(jt_reference_filter)
