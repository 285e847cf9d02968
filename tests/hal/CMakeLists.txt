# hal tests: the Linux buses through the fake OS seam (exact ioctl contents, errors) and the
# chip drivers against the host_sim register-level emulators; the chip sources (data-ready,
# events, faults) through the emulators. See cmake/JumptrackTesting.cmake.
jt_add_cpputest(NAME jt_hal_tests
  SOURCES
    test_buses.cpp
    test_icm42688.cpp
    test_mpu6050.cpp
    test_chip_source.cpp
    test_data_ready.cpp
    test_mpu_family.cpp
  LIBS jt_hal jt_host_sim
  GROUPS HalSpidev HalI2c HalIcm42688Probe HalIcm42688Config HalIcm42688Fifo HalMpu6050
         HalIcm42688Source HalMpuSource HalGpiodDataReady HalTimerDataReady HalMpuFamily
         HalChipFactory
)
