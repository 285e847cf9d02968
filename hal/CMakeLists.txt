# HAL: IMU sample type, register bus (Linux spidev / i2c-dev through an injectable OS seam),
# chip drivers, data-ready sources and chip sources (issue 7). Linux kernel headers plus
# libgpiod 1.6 (pkg-config libgpiod, scripts/install-deps.sh installs it for the host and for
# arm64 / armhf); builds for aarch64 and armhf too.
add_library(jt_hal STATIC
  src/linux_os.cpp
  src/spidev_bus.cpp
  src/i2c_bus.cpp
  src/linux_delay.cpp
  src/icm42688.cpp
  src/mpu6050.cpp
  src/imu_source.cpp
  src/data_ready.cpp
  src/libgpiod_api.cpp
  src/chip_source.cpp
)
# BUILD_INTERFACE / INSTALL_INTERFACE: the exported jumptrack::hal (cmake/JumptrackInstall.cmake).
target_include_directories(jt_hal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(jt_hal PUBLIC jt_core)  # core's ImuSample, which the drivers produce
jt_set_warnings(jt_hal)

# libgpiod for the interrupt line. Without it (e.g. a cross build whose libgpiod-dev:<arch> is
# missing) the HAL still builds: a configured [device.data_ready] gpio_chip then fails at
# start-up with ENOSYS, and the timer data-ready (gpio_chip = "") works as before.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(JT_LIBGPIOD QUIET IMPORTED_TARGET libgpiod>=1.6)
endif()
if(JT_LIBGPIOD_FOUND)
  message(STATUS "jt_hal: libgpiod ${JT_LIBGPIOD_VERSION} found: GPIO data-ready enabled")
  target_link_libraries(jt_hal PRIVATE PkgConfig::JT_LIBGPIOD)
  target_compile_definitions(jt_hal PRIVATE JT_HAVE_LIBGPIOD=1)
  # A static library's PRIVATE link dependency still reaches its consumers' link line.
else()
  message(STATUS "jt_hal: libgpiod (pkg-config libgpiod >= 1.6) not found: GPIO data-ready "
                 "disabled, only the timer data-ready works (install libgpiod-dev "
                 "for ${CMAKE_SYSTEM_PROCESSOR}, see scripts/install-deps.sh)")
  target_compile_definitions(jt_hal PRIVATE JT_HAVE_LIBGPIOD=0)
endif()
