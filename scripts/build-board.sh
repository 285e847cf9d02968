#!/usr/bin/env bash
# Cross-builds jumptrack for a board and packages it as a .deb (CPack). See docs/board-setup.md.
#
#   scripts/build-board.sh aarch64 [BUILD_DIR]   64-bit Raspberry Pi OS / Debian arm64
#   scripts/build-board.sh armhf   [BUILD_DIR]   32-bit Raspberry Pi OS / Debian armhf (Pi 2 and later)
#
# BUILD_DIR defaults to build/<arch>, the directory scripts/test.sh builds for its cross passes,
# configured with the same toolchain file and options (scripts/lib/cross.sh): after a test run
# the configure and build are no-ops and only cpack runs (a few seconds).
# Output: BUILD_DIR/package/jumptrack_<version>_<arm64|armhf>.deb; its path is also written to
# BUILD_DIR/package-file.txt. Environment: JT_JOBS=N (default 2), JT_CMAKE_ARGS, JT_CCACHE, JT_FRESH
# as in scripts/test.sh.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
# shellcheck source=lib/cross.sh
source "$ROOT/scripts/lib/cross.sh"

die() { echo "build-board.sh: $*" >&2; exit 1; }
usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }

case "${1:-}" in
  -h|--help) usage; exit 0 ;;
  "") usage >&2; exit 2 ;;
esac
arch=$1
[[ $# -le 2 ]] || { echo "build-board.sh: too many arguments (usage: build-board.sh aarch64|armhf [BUILD_DIR])" >&2; exit 2; }
if ! jt_cross_setup "$arch"; then
  echo "build-board.sh: unknown architecture '$arch': use aarch64 (64-bit OS, Debian arm64) or armhf (32-bit OS, Debian armhf)" >&2
  exit 2
fi
dir=${2:-build/$arch}
JOBS=${JT_JOBS:-2}

# ---- what the build and the package need, each with the Debian package that provides it
need_tool() {  # need_tool COMMAND PACKAGE
  command -v "$1" >/dev/null ||
    die "$1 not found: install the package $2 (sudo apt-get install $2, or scripts/install-deps.sh --cross)"
}
need_tool cmake cmake
need_tool ninja ninja-build
need_tool "$JT_TRIPLE-g++" "$JT_CROSS_COMPILER_PKG"
need_tool "$JT_TRIPLE-objdump" "binutils-$JT_TRIPLE"
need_tool cpack cmake
need_tool dpkg-deb dpkg
need_tool dpkg-shlibdeps dpkg-dev
missing=()
for p in libsqlite3-dev libtomlplusplus-dev libgpiod-dev libcpputest-dev; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p:$JT_DEB_ARCH" 2>/dev/null || true)
  [[ $status == installed ]] || missing+=("$p:$JT_DEB_ARCH")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  foreign=$(dpkg --print-foreign-architectures | tr '\n' ' ')
  hint="sudo apt-get install ${missing[*]}"
  [[ " $foreign " == *" $JT_DEB_ARCH "* ]] || hint="sudo dpkg --add-architecture $JT_DEB_ARCH && sudo apt-get update && $hint"
  die "the $JT_DEB_ARCH libraries are missing: ${missing[*]} ($hint, or scripts/install-deps.sh --cross)"
fi

# ---- configure (no-op on a tree scripts/test.sh built), build, package
echo "[build-board] $arch: configure $dir"
jt_configure "$dir" "${JT_CROSS_ARGS[@]}"
echo "[build-board] $arch: build $dir (-j $JOBS)"
cmake --build "$dir" -j "$JOBS"

echo "[build-board] $arch: cpack (DEB)"
rm -rf "$dir/package"
# dpkg-shlibdeps (CPACK_DEBIAN_PACKAGE_SHLIBDEPS) works out Depends, reading the binary with
# $JT_TRIPLE-objdump and the libraries in /usr/lib/$JT_TRIPLE (DEB_HOST_ARCH, cmake/JumptrackInstall.cmake).
(cd "$dir" && cpack -G DEB --config CPackConfig.cmake -B "$PWD/package") ||
  die "cpack failed in $dir (see the output above; _CPack_Packages/ holds its logs)"
shopt -s nullglob
debs=("$dir"/package/jumptrack_*_"$JT_DEB_ARCH".deb)
[[ ${#debs[@]} == 1 ]] || die "expected one jumptrack_*_$JT_DEB_ARCH.deb in $dir/package, found ${#debs[@]}"
deb=$(cd "$(dirname "${debs[0]}")" && pwd)/$(basename "${debs[0]}")
echo "$deb" > "$dir/package-file.txt"
echo "[build-board] $arch: $deb"
dpkg-deb -f "$deb" Package Version Architecture Depends
