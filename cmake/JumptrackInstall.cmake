# Install rules and the .deb (CPack). Included from the top-level CMakeLists.txt after every
# library and program target exists; docs/board-setup.md shows both uses.
#
#   cmake --install BUILD --prefix P     component Development: lib/libjt_core.a, lib/libjt_hal.a,
#                                        include/jumptrack/{core,hal}/, lib/cmake/jumptrack/
#                                        (find_package(jumptrack): jumptrack::core, jumptrack::hal)
#                                        component Runtime: bin/jumptrack,
#                                        share/jumptrack/configs/*.toml,
#                                        lib/systemd/system/jumptrack.service
#   cpack --config BUILD/CPackConfig.cmake   jumptrack_<version>_<arch>.deb: the Runtime
#                                        component under /usr (scripts/build-board.sh)
# Nothing here depends on a test or benchmark target.
include(CMakePackageConfigHelpers)

set(JT_CMAKE_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/jumptrack)
# The unit's place relative to the prefix: /usr/lib/systemd/system in the .deb (bookworm is
# merged-/usr), /usr/local/lib/systemd/system for `cmake --install` with the default prefix;
# systemd reads both.
set(JT_SYSTEMD_UNIT_DIR lib/systemd/system CACHE STRING
    "systemd unit directory, relative to the install prefix")

# ---- libraries, headers, CMake package (Development)
set_target_properties(jt_core PROPERTIES EXPORT_NAME core)
set_target_properties(jt_hal PROPERTIES EXPORT_NAME hal)
install(TARGETS jt_core jt_hal EXPORT jumptrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/ ${PROJECT_SOURCE_DIR}/hal/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT Development
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT jumptrackTargets NAMESPACE jumptrack::
  DESTINATION ${JT_CMAKE_PACKAGE_DIR} COMPONENT Development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/jumptrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/jumptrackConfig.cmake INSTALL_DESTINATION ${JT_CMAKE_PACKAGE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/jumptrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/jumptrackConfig.cmake ${PROJECT_BINARY_DIR}/jumptrackConfigVersion.cmake
  DESTINATION ${JT_CMAKE_PACKAGE_DIR} COMPONENT Development)

# ---- the program, its example configurations and the systemd unit (Runtime)
if(TARGET jumptrack)
  install(TARGETS jumptrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
endif()
file(GLOB JT_EXAMPLE_CONFIGS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/*.toml)
install(FILES ${JT_EXAMPLE_CONFIGS}
  DESTINATION ${CMAKE_INSTALL_DATADIR}/jumptrack/configs COMPONENT Runtime)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/jumptrack.service
  DESTINATION ${JT_SYSTEMD_UNIT_DIR} COMPONENT Runtime)

# ---- the .deb: the Runtime component only (the board needs the program, not the headers)
set(JT_DEB_ARCH_aarch64 arm64)
set(JT_DEB_ARCH_arm armhf)
set(JT_DEB_ARCH_x86_64 amd64)
if(NOT DEFINED JT_DEB_ARCH_${CMAKE_SYSTEM_PROCESSOR})
  message(STATUS "jumptrack: no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}: no .deb")
  return()
endif()
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME jumptrack)
set(CPACK_PACKAGE_VENDOR "jumptrack")
set(CPACK_PACKAGE_CONTACT "jumptrack maintainers <jumptrack@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "inertial motion tracker for small Linux boards")
set(CPACK_PACKAGE_DESCRIPTION
    "jumptrack run reads an IMU (ICM-42688-P, MPU-6050 family) over spidev / i2c-dev, runs a\n 25-state EKF per sample, smooths every movement (RTS) and records into SQLite.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};jumptrack;Runtime;/")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)   # jumptrack_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${JT_DEB_ARCH_${CMAKE_SYSTEM_PROCESSOR}})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.invalid/jumptrack")
# Depends: dpkg-shlibdeps on the installed binary (the package names and minimum versions of
# the libraries in its NEEDED entries: libc6, libstdc++6, libgcc-s1, libsqlite3-0,
# libtomlplusplus3, libgpiod2). For a cross build it must read the binary with
# <triple>-objdump and look in the target's multiarch copies (/usr/lib/<triple>, packages
# libX:<arch>): DEB_HOST_ARCH tells it, set by the project config file that cpack loads, so a
# plain `cpack` in the build dir works as well as scripts/build-board.sh.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/CPackProjectConfig.cmake CONTENT
     "set(ENV{DEB_HOST_ARCH} @CPACK_DEBIAN_PACKAGE_ARCHITECTURE@)\n" @ONLY)
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_BINARY_DIR}/CPackProjectConfig.cmake)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/deb/postinst
    ${PROJECT_SOURCE_DIR}/packaging/deb/prerm
    ${PROJECT_SOURCE_DIR}/packaging/deb/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
