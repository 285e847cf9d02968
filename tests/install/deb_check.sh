#!/usr/bin/env bash
# Checks a jumptrack .deb made by scripts/build-board.sh (run by scripts/test.sh's cross passes).
#
#   deb_check.sh DEB aarch64|armhf
#
# Control: Package jumptrack, Architecture arm64 / armhf, and Depends names the package of every
# shared library the packaged binary needs (its NEEDED entries, objdump -p, looked up with
# dpkg -S in the target's multiarch directories), at least libc6, libstdc++6, libsqlite3-0,
# libtomlplusplus3 and libgpiod2. Contents: /usr/bin/jumptrack for that machine, the systemd
# unit, the example configurations.
set -euo pipefail
deb=$1 arch=$2
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
# shellcheck source=../../scripts/lib/cross.sh
source "$ROOT/scripts/lib/cross.sh"
jt_cross_setup "$arch" || { echo "deb_check.sh: unknown architecture '$arch'" >&2; exit 2; }

fails=0
fail() { echo "deb_check: FAIL: $*"; fails=$((fails + 1)); }
[[ -f $deb ]] || { echo "deb_check: FAIL: $deb does not exist"; exit 1; }

echo "== dpkg-deb -I $(basename "$deb")"
dpkg-deb -I "$deb" | sed -n '/^ [A-Z][A-Za-z-]*: /,$p' | sed '/^ *$/d'
field() { dpkg-deb -f "$deb" "$1"; }
[[ $(field Package) == jumptrack ]] || fail "Package is '$(field Package)', not jumptrack"
[[ $(field Architecture) == "$JT_DEB_ARCH" ]] || fail "Architecture is '$(field Architecture)', not $JT_DEB_ARCH"
depends=$(field Depends)
# Package names in Depends, without versions and alternatives' separators.
dep_names=" $(sed -E 's/\([^)]*\)//g; s/[,|]/ /g' <<< "$depends" | tr -s ' ' | sed 's/^ //') "

tmp=$(mktemp -d "${TMPDIR:-/tmp}/jt_deb.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
dpkg-deb -c "$deb" > "$tmp/contents"
dpkg-deb -x "$deb" "$tmp/root"
echo "== dpkg-deb -c (files)"
awk '$1 !~ /^d/ { print "  " $NF }' "$tmp/contents"
for f in ./usr/bin/jumptrack ./usr/lib/systemd/system/jumptrack.service \
         ./usr/share/jumptrack/configs/device-icm42688.toml ./usr/share/jumptrack/configs/device-mpu6050.toml; do
  grep -q " $f\$" "$tmp/contents" || fail "$f is not in the package"
done
if grep -q -E '\.a$|\.hpp$|jumptrackConfig' "$tmp/contents"; then fail "development files in the runtime package"; fi

bin=$tmp/root/usr/bin/jumptrack
if [[ -f $bin ]]; then
  machine=$("$JT_TRIPLE-objdump" -f "$bin" 2>/dev/null | sed -n 's/.*file format //p' || true)
  case "$JT_DEB_ARCH:$machine" in
    arm64:elf64-littleaarch64|armhf:elf32-littlearm) ;;
    *) fail "usr/bin/jumptrack is '${machine:-not readable by $JT_TRIPLE-objdump}', not a $JT_DEB_ARCH binary" ;;
  esac
  mapfile -t needed < <("$JT_TRIPLE-objdump" -p "$bin" 2>/dev/null | awk '$1 == "NEEDED" { print $2 }')
  [[ ${#needed[@]} -gt 0 ]] || fail "usr/bin/jumptrack has no NEEDED entries"
  for so in "${needed[@]}"; do
    pkg=""
    for d in /usr/lib/"$JT_TRIPLE" /lib/"$JT_TRIPLE"; do
      pkg=$(dpkg -S "$d/$so" 2>/dev/null | head -n 1 | cut -d: -f1) && [[ -n $pkg ]] && break
    done
    if [[ -z $pkg ]]; then fail "no $JT_DEB_ARCH package holds $so (NEEDED by jumptrack)"; continue; fi
    printf '  NEEDED %-22s -> %-18s ' "$so" "$pkg"
    if [[ $dep_names == *" $pkg "* ]]; then echo "in Depends"; else echo "MISSING"; fail "Depends lacks $pkg ($so)"; fi
  done
fi
for pkg in libc6 libstdc++6 libsqlite3-0 libtomlplusplus3 libgpiod2; do
  [[ $dep_names == *" $pkg "* ]] || fail "Depends lacks $pkg"
done

if ((fails)); then echo "deb_check: $(basename "$deb"): $fails failure(s)"; exit 1; fi
echo "deb_check: $(basename "$deb") ok (Architecture $JT_DEB_ARCH; Depends: $depends)"
