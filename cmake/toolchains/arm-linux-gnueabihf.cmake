# Cross toolchain for 32-bit ARM hard-float Linux (Raspberry Pi 2/3/4 running a 32-bit
# OS, other ARMv7 boards), using Debian's cross compiler and Debian multiarch armhf
# libraries:
#
#   scripts/install-deps.sh --cross      # g++-arm-linux-gnueabihf, qemu-user, *:armhf
#   cmake -S . -B build/armhf -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-linux-gnueabihf.cmake -DJT_BUILD_BENCH=OFF
#
# Libraries come from two places, both searched (see docs/building.md):
#   /usr/arm-linux-gnueabihf            the cross toolchain's own libc/libstdc++ (libc6-dev-armhf-cross)
#   /usr/lib/arm-linux-gnueabihf, /usr/include, /usr/share
#                                       Debian multiarch packages such as libcpputest-dev:armhf,
#                                       libsqlite3-dev:armhf, libtomlplusplus-dev:armhf, and
#                                       the arch-independent Eigen and CLI11 packages.
# No -march/-mcpu flags are set: the Debian armhf baseline (ARMv7-A, VFPv3-D16, Thumb-2)
# runs on the Pi 2 and later (not on the ARMv6 Pi 1 / Zero / Zero W).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(JT_CROSS_TRIPLE arm-linux-gnueabihf)
set(CMAKE_C_COMPILER   ${JT_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${JT_CROSS_TRIPLE}-g++)
# find_library()/find_package() look in <prefix>/lib/arm-linux-gnueabihf first.
set(CMAKE_LIBRARY_ARCHITECTURE ${JT_CROSS_TRIPLE})

# Search roots: the cross sysroot, then the host root "/" (which holds the
# multiarch target libraries in /usr/lib/arm-linux-gnueabihf and the
# arch-independent headers and CMake configs in /usr/include and /usr/share:
# Eigen3Config.cmake in /usr/share/eigen3/cmake, CLI11Config.cmake in
# /usr/share/cmake/CLI11). Host x86_64 libraries are not picked up because Debian puts them
# in /usr/lib/x86_64-linux-gnu, which is not a search directory here.
set(CMAKE_FIND_ROOT_PATH /usr/${JT_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)   # tools (qemu, python, sqlite3) run on the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (FindPkgConfig) must read the armhf .pc files, not the host ones.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${JT_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Run target binaries (ctest, add_custom_command with a target executable)
# under qemu user-mode emulation.
#  -L /usr/arm-linux-gnueabihf the loader /lib/ld-linux-armhf.so.3 comes from the cross libc.
#  -E LD_LIBRARY_PATH=...      libc.so.6/libstdc++ must come from the same place as that
#                              loader: without it ld.so.cache points the loader at the multiarch
#                              libc6:armhf copy in /lib/arm-linux-gnueabihf, whose version
#                              (security updates) differs from libc6-armhf-cross, and any program
#                              that starts a thread hangs or crashes. Multiarch-only libraries
#                              (libsqlite3, libtomlplusplus, libgpiod) are still found in
#                              /usr/lib/arm-linux-gnueabihf after that.
# Pass -DCMAKE_CROSSCOMPILING_EMULATOR=... on the command line to override.
if(NOT DEFINED CMAKE_CROSSCOMPILING_EMULATOR)
  set(CMAKE_CROSSCOMPILING_EMULATOR
      "qemu-arm;-L;/usr/${JT_CROSS_TRIPLE};-E;LD_LIBRARY_PATH=/usr/${JT_CROSS_TRIPLE}/lib")
endif()
