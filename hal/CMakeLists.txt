# HAL: IMU sample type and source interface now; bus, drivers and data-ready come with issue 7.
add_library(jt_hal INTERFACE)
target_include_directories(jt_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
