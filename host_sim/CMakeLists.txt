# host_sim: motion generators and the IMU error model (issue 3); register-level chip
# emulators (issue 7: ICM-42688-P, MPU-6050 family), their data-ready and EmulatedChipSource. Host only: double precision, allocates freely.
add_library(jt_host_sim STATIC
  src/random.cpp
  src/trajectory.cpp
  src/motion.cpp
  src/sensor_profile.cpp
  src/imu_model.cpp
  src/simulator.cpp
  src/pose_sequence.cpp
  src/icm42688_emulator.cpp
  src/mpu6050_emulator.cpp
  src/emulated_data_ready.cpp
  src/emulated_chip_source.cpp
)
target_include_directories(jt_host_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jt_host_sim PUBLIC jt_core jt_hal)
jt_set_warnings(jt_host_sim)
