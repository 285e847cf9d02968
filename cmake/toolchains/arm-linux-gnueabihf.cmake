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
set(CMAKE_SYSTEM_PROCESSOR arm)
set(JT_CROSS_TRIPLE arm-linux-gnueabihf)
set(JT_CROSS_QEMU qemu-arm)
# Compilers, search roots, pkg-config and the qemu emulator for ctest:
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
