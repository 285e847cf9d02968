# Shared by scripts/test.sh and scripts/build-board.sh (sourced, not run): the one definition
# of how a build directory is configured, so that the board package step reuses the tree the
# aarch64 / armhf test passes built (the configure is then a no-op).
#
#   jt_cross_setup ARCH   ARCH = aarch64 | armhf; sets JT_TRIPLE, JT_DEB_ARCH,
#                         JT_CROSS_COMPILER_PKG and JT_CROSS_ARGS (the cmake arguments)
#   jt_configure DIR ARGS...
#                         (re)configure a Ninja build dir with ARGS, ccache when installed
#                         (JT_CCACHE=0: not), JT_CMAKE_ARGS appended, JT_FRESH=1 deletes DIR first

# jt_cross_setup ARCH: returns 2 for an unknown ARCH.
jt_cross_setup() {
  local root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
  case "$1" in
    aarch64)
      JT_TRIPLE=aarch64-linux-gnu JT_DEB_ARCH=arm64 JT_CROSS_COMPILER_PKG=g++-aarch64-linux-gnu
      # The emulator is the toolchain file's default, spelled out here so the log shows it.
      # LD_LIBRARY_PATH keeps the loader and libc from the same package (see the toolchain file).
      JT_CROSS_ARGS=(-DCMAKE_BUILD_TYPE=Release
        -DCMAKE_TOOLCHAIN_FILE="$root/cmake/toolchains/aarch64-linux-gnu.cmake"
        "-DCMAKE_CROSSCOMPILING_EMULATOR=qemu-aarch64;-L;/usr/aarch64-linux-gnu;-E;LD_LIBRARY_PATH=/usr/aarch64-linux-gnu/lib"
        -DJT_BUILD_BENCH=OFF) ;;
    armhf)
      JT_TRIPLE=arm-linux-gnueabihf JT_DEB_ARCH=armhf JT_CROSS_COMPILER_PKG=g++-arm-linux-gnueabihf
      JT_CROSS_ARGS=(-DCMAKE_BUILD_TYPE=Release
        -DCMAKE_TOOLCHAIN_FILE="$root/cmake/toolchains/arm-linux-gnueabihf.cmake"
        -DJT_BUILD_BENCH=OFF) ;;
    *) return 2 ;;
  esac
}

jt_configure() {
  local dir=$1; shift
  local extra=()
  read -r -a extra <<< "${JT_CMAKE_ARGS:-}"
  if [[ ${JT_FRESH:-0} == 1 ]]; then rm -rf "$dir"; fi
  # A directory made by another generator cannot be reused with Ninja.
  if [[ -f $dir/CMakeCache.txt ]] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$dir/CMakeCache.txt"; then
    echo "[configure] $dir was not configured with Ninja: deleting it"
    rm -rf "$dir"
  fi
  local launcher=()
  if command -v ccache >/dev/null && [[ ${JT_CCACHE:-1} == 1 ]]; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S . -B "$dir" -G Ninja "${launcher[@]}" "$@" "${extra[@]}"
}
