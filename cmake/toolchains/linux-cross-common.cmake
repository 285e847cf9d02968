# The part of the Debian cross toolchains that does not depend on the target: included by
# aarch64-linux-gnu.cmake and arm-linux-gnueabihf.cmake after they set CMAKE_SYSTEM_PROCESSOR,
# JT_CROSS_TRIPLE (e.g. aarch64-linux-gnu) and JT_CROSS_QEMU (e.g. qemu-aarch64).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER   ${JT_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${JT_CROSS_TRIPLE}-g++)
# find_library()/find_package() look in <prefix>/lib/<triple> first.
set(CMAKE_LIBRARY_ARCHITECTURE ${JT_CROSS_TRIPLE})

# Search roots: the cross sysroot, then the host root "/" (which holds the
# multiarch target libraries in /usr/lib/<triple> and the
# arch-independent headers and CMake configs in /usr/include and /usr/share:
# Eigen3Config.cmake in /usr/share/eigen3/cmake, CLI11Config.cmake in
# /usr/share/cmake/CLI11). Host x86_64 libraries are not picked up because Debian puts them
# in /usr/lib/x86_64-linux-gnu, which is not a search directory here.
set(CMAKE_FIND_ROOT_PATH /usr/${JT_CROSS_TRIPLE} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)   # tools (qemu, python, sqlite3) run on the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (FindPkgConfig) must read the target's .pc files, not the host ones.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${JT_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Run target binaries (ctest, add_custom_command with a target executable)
# under qemu user-mode emulation.
#  -L /usr/<triple>            the loader (/lib/ld-linux-aarch64.so.1, /lib/ld-linux-armhf.so.3)
#                              comes from the cross libc.
#  -E LD_LIBRARY_PATH=...      libc.so.6/libstdc++ must come from the same place as that
#                              loader: without it ld.so.cache points the loader at the multiarch
#                              libc6:<arch> copy in /lib/<triple>, whose version (security
#                              updates) differs from libc6-<arch>-cross, and any program
#                              that starts a thread hangs or crashes. Multiarch-only libraries
#                              (libsqlite3, libtomlplusplus, libgpiod) are still found in
#                              /usr/lib/<triple> after that.
# Pass -DCMAKE_CROSSCOMPILING_EMULATOR=... on the command line to override.
if(NOT DEFINED CMAKE_CROSSCOMPILING_EMULATOR)
  set(CMAKE_CROSSCOMPILING_EMULATOR
      "${JT_CROSS_QEMU};-L;/usr/${JT_CROSS_TRIPLE};-E;LD_LIBRARY_PATH=/usr/${JT_CROSS_TRIPLE}/lib")
endif()
