# HAL: IMU sample type, register bus (Linux spidev / i2c-dev through an injectable OS seam) and
# chip drivers (issue 7). Only Linux kernel headers: builds for aarch64 and armhf too.
add_library(jt_hal STATIC
  src/status.cpp
  src/linux_os.cpp
  src/spidev_bus.cpp
  src/i2c_bus.cpp
  src/linux_delay.cpp
  src/icm42688.cpp
  src/mpu6050.cpp
  src/imu_source.cpp
)
target_include_directories(jt_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
jt_set_warnings(jt_hal)
