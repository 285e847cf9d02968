#!/usr/bin/env bash
# cmake --install of a jumptrack build into a temporary prefix, then checks the installed tree
# and builds and runs a find_package(jumptrack) consumer against it (tests/install/consumer).
#
#   install_test.sh BUILD_DIR CONSUMER_SRC CMAKE CXX JUMPTRACK_BINARY [CROSSCOMPILING]
#
# Exits 77 (CTest SKIP_RETURN_CODE) when CROSSCOMPILING is ON: the consumer could not run here
# (tests/CMakeLists.txt does not register the test for a cross build in the first place).
set -euo pipefail
build=$1 consumer_src=$2 cmake=$3 cxx=$4 jumptrack_bin=$5

if [[ ${6:-OFF} == ON || ${6:-OFF} == TRUE || ${6:-OFF} == 1 ]]; then
  echo "SKIPPED: $build is a cross build (CMAKE_CROSSCOMPILING): the consumer could not run here"
  exit 77
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/jt_install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

echo "== cmake --install $build --prefix $prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$tmp/install.log" 2>&1 ||
  { cat "$tmp/install.log"; echo "FAIL: cmake --install"; exit 1; }
echo "$(grep -c '^-- Installing' "$tmp/install.log") files installed"

# ---- the installed tree
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:[A-Z]*=//p' "$build/CMakeCache.txt")
libdir=${libdir:-lib}
expect=(
  bin/jumptrack
  "$libdir/libjt_core.a" "$libdir/libjt_hal.a"
  include/jumptrack/core/ekf.hpp include/jumptrack/core/state.hpp include/jumptrack/core/quaternion.hpp
  include/jumptrack/hal/imu_sample.hpp include/jumptrack/hal/imu_source.hpp include/jumptrack/hal/chip_source.hpp
  "$libdir/cmake/jumptrack/jumptrackConfig.cmake" "$libdir/cmake/jumptrack/jumptrackConfigVersion.cmake"
  "$libdir/cmake/jumptrack/jumptrackTargets.cmake"
  share/jumptrack/configs/device-icm42688.toml share/jumptrack/configs/device-mpu6050.toml
  share/jumptrack/configs/sim.toml
  lib/systemd/system/jumptrack.service
)
for f in "${expect[@]}"; do [[ -f $prefix/$f ]] || fail "$f is not installed"; done
[[ -x $prefix/bin/jumptrack ]] || fail "bin/jumptrack is not executable"
cmp -s "$prefix/bin/jumptrack" "$jumptrack_bin" || fail "bin/jumptrack differs from the built $jumptrack_bin"
# Every example configuration, every header of core/ and hal/.
src=$(cd "$consumer_src/../../.." && pwd)
for f in "$src"/configs/*.toml; do
  [[ -f $prefix/share/jumptrack/configs/$(basename "$f") ]] || fail "configs/$(basename "$f") is not installed"
done
for f in "$src"/core/include/jumptrack/core/*.hpp "$src"/hal/include/jumptrack/hal/*.hpp; do
  rel=${f#"$src"/*/include/}
  cmp -s "$f" "$prefix/include/$rel" || fail "include/$rel is missing or differs"
done
unit=$prefix/lib/systemd/system/jumptrack.service
if [[ -f $unit ]]; then
  grep -q '^ExecStart=jumptrack run --config /etc/jumptrack/device.toml' "$unit" || fail "the unit's ExecStart"
  grep -q '^Restart=on-failure' "$unit" || fail "the unit's Restart="
  grep -q '^LimitMEMLOCK=infinity' "$unit" || fail "the unit's LimitMEMLOCK="
  grep -q '^LimitRTPRIO=99' "$unit" || fail "the unit's LimitRTPRIO="
  # systemd's own parser (unknown keys, wrong sections), with ExecStart made absolute: verify
  # resolves a bare name in systemd's fixed path, where this prefix's jumptrack is not.
  if command -v systemd-analyze >/dev/null; then
    sed "s|^ExecStart=jumptrack |ExecStart=$prefix/bin/jumptrack |" "$unit" > "$tmp/jumptrack.service"
    if ! systemd-analyze verify --man=no "$tmp/jumptrack.service" > "$tmp/verify.log" 2>&1 || [[ -s $tmp/verify.log ]]; then
      cat "$tmp/verify.log"; fail "systemd-analyze verify of the unit"
    fi
  else
    echo "note: systemd-analyze not installed: the unit's syntax is not verified"
  fi
fi
# Neither tests nor the build tree leak into the prefix; targets point into the prefix only.
if find "$prefix" -name '*_tests' | grep -q .; then fail "a test binary was installed"; fi
if grep -rq "$(cd "$build" && pwd)" "$prefix/$libdir/cmake/jumptrack"; then
  fail "the CMake package refers to the build directory"
fi
"$prefix/bin/jumptrack" --help > /dev/null || fail "bin/jumptrack --help"

# ---- a consumer: find_package(jumptrack REQUIRED), jumptrack::core + jumptrack::hal
echo "== consumer: configure against $prefix"
if ! "$cmake" -S "$consumer_src" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
     -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log" 2>&1; then
  cat "$tmp/configure.log"; fail "the consumer does not configure"
elif ! "$cmake" --build "$tmp/consumer" > "$tmp/build.log" 2>&1; then
  cat "$tmp/build.log"; fail "the consumer does not build"
else
  # It must have used the installed headers, not the source tree.
  if grep -rq -- "$src/core/include\|$src/hal/include" "$tmp/consumer/CMakeFiles" 2>/dev/null; then
    fail "the consumer was compiled against the source tree's headers"
  fi
  "$tmp/consumer/consumer" || fail "the consumer's filter check"
fi

if ((fails)); then echo "install test: $fails failure(s)"; exit 1; fi
echo "install test: ok (${#expect[@]} files checked, consumer built and run)"
