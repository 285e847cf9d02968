# Cross toolchain for 64-bit ARM Linux (Raspberry Pi 3/4/5 with a 64-bit OS,
# other Cortex-A53/A72/A76 boards), using Debian's cross compiler and
# Debian multiarch arm64 libraries:
#
#   scripts/install-deps.sh --cross      # g++-aarch64-linux-gnu, qemu-user, *:arm64
#   cmake -S . -B build/aarch64 -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake -DJT_BUILD_BENCH=OFF
#
# Libraries come from two places, both searched (see docs/building.md):
#   /usr/aarch64-linux-gnu              the cross toolchain's own libc/libstdc++ (libc6-dev-arm64-cross)
#   /usr/lib/aarch64-linux-gnu, /usr/include, /usr/share
#                                       Debian multiarch packages such as libcpputest-dev:arm64,
#                                       libsqlite3-dev:arm64, libtomlplusplus-dev:arm64, and
#                                       the arch-independent Eigen and CLI11 packages.
# No -march/-mcpu flags are set: the Debian arm64 baseline (armv8-a) runs on every Pi.
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(JT_CROSS_TRIPLE aarch64-linux-gnu)
set(JT_CROSS_QEMU qemu-aarch64)
# Compilers, search roots, pkg-config and the qemu emulator for ctest:
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
