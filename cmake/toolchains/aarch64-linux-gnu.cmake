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
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(JT_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER   ${JT_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${JT_CROSS_TRIPLE}-g++)
# find_library()/find_package() look in <prefix>/lib/aarch64-linux-gnu first.
set(CMAKE_LIBRARY_ARCHITECTURE ${JT_CROSS_TRIPLE})

# Search roots: the cross sysroot, then the host root "/" (which holds the
# multiarch target libraries in /usr/lib/aarch64-linux-gnu and the
# arch-independent headers and CMake configs in /usr/include and /usr/share:
# Eigen3Config.cmake in /usr/share/eigen3/cmake, CLI11Config.cmake in
# /usr/share/cmake/CLI11). Host x86_64 libraries are not picked up because Debian puts them
# in /usr/lib/x86_64-linux-gnu, which is not a search directory here.
set(CMAKE_FIND_ROOT_PATH /usr/${JT_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)   # tools (qemu, python, sqlite3) run on the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (FindPkgConfig) must read the arm64 .pc files, not the host ones.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${JT_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Run target binaries (ctest, add_custom_command with a target executable)
# under qemu user-mode emulation.
#  -L /usr/aarch64-linux-gnu   the loader /lib/ld-linux-aarch64.so.1 comes from the cross libc.
#  -E LD_LIBRARY_PATH=...      libc.so.6/libstdc++ must come from the same place as that
#                              loader: without it ld.so.cache points the loader at the multiarch
#                              libc6:arm64 copy in /lib/aarch64-linux-gnu, whose version
#                              (security updates) differs from libc6-arm64-cross, and any program
#                              that starts a thread hangs or crashes. Multiarch-only libraries
#                              (libsqlite3, libtomlplusplus, libgpiod) are still found in
#                              /usr/lib/aarch64-linux-gnu after that.
# Pass -DCMAKE_CROSSCOMPILING_EMULATOR=... on the command line to override.
if(NOT DEFINED CMAKE_CROSSCOMPILING_EMULATOR)
  set(CMAKE_CROSSCOMPILING_EMULATOR
      "qemu-aarch64;-L;/usr/${JT_CROSS_TRIPLE};-E;LD_LIBRARY_PATH=/usr/${JT_CROSS_TRIPLE}/lib")
endif()
