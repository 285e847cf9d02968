#!/usr/bin/env bash
# Installs the Debian packages jumptrack needs (Debian 12 "bookworm").
#
#   scripts/install-deps.sh            host + cross packages (what scripts/test.sh needs)
#   scripts/install-deps.sh --host     host build only (native build, tests, demo)
#   scripts/install-deps.sh --cross    cross toolchains, qemu and arm64/armhf libraries only
#   scripts/install-deps.sh --print    list the packages and exit
#
# Idempotent: when every package is already installed it changes nothing and
# runs no apt-get at all, so reruns take well under a second. Otherwise it
# adds the arm64/armhf dpkg architectures if needed, runs `apt-get update`
# once and installs only what is missing (non-interactive, no recommends).
# Uses sudo when not run as root.
set -euo pipefail

HOST_PKGS=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libcpputest-dev libgpiod-dev libsqlite3-dev
  libcli11-dev libtomlplusplus-dev libbenchmark-dev
  python3-numpy python3-matplotlib sqlite3 jq
  python3-pil                 # tools/animate_run.py writes its .gif with Pillow (docs/plots.md)
  clang-format clang-tidy
  clang-14 libfuzzer-14-dev   # scripts/fuzz.sh: libFuzzer targets (docs/fuzzing.md)
)
# Cross compilers and user-mode emulator (native packages).
CROSS_TOOL_PKGS=(g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user)
# Target libraries from Debian multiarch, installed once per foreign architecture.
# All are "Multi-Arch: same", so they coexist with the amd64 copies (apt keeps
# the versions in lock-step and may upgrade the host copy, e.g. libc6, to match).
# Eigen and CLI11 are header-only "Architecture: all" packages: the host copy serves.
CROSS_LIB_PKGS=(libcpputest-dev libsqlite3-dev libtomlplusplus-dev libgpiod-dev)
CROSS_ARCHES=(arm64 armhf)

want_host=0 want_cross=0 print_only=0
for arg in "$@"; do
  case "$arg" in
    --host) want_host=1 ;;
    --cross) want_cross=1 ;;
    --all) want_host=1; want_cross=1 ;;
    --print) print_only=1 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done
if [[ $want_host == 0 && $want_cross == 0 ]]; then want_host=1; want_cross=1; fi

log() { printf '[install-deps] %s\n' "$*"; }

if ! command -v dpkg >/dev/null || ! command -v apt-get >/dev/null; then
  echo "install-deps.sh: this script needs a Debian/Ubuntu system (dpkg + apt-get)" >&2
  exit 1
fi

SUDO=()
if [[ $(id -u) != 0 ]]; then
  if command -v sudo >/dev/null; then SUDO=(sudo); else
    echo "install-deps.sh: not root and sudo is not installed" >&2; exit 1
  fi
fi

native_arch=$(dpkg --print-architecture)
wanted=()
if [[ $want_host == 1 ]]; then wanted+=("${HOST_PKGS[@]}"); fi
if [[ $want_cross == 1 ]]; then
  wanted+=("${CROSS_TOOL_PKGS[@]}")
  for a in "${CROSS_ARCHES[@]}"; do
    for p in "${CROSS_LIB_PKGS[@]}"; do wanted+=("$p:$a"); done
  done
fi

if [[ $print_only == 1 ]]; then printf '%s\n' "${wanted[@]}"; exit 0; fi

# Names of the installed packages as dpkg prints them: "foo" for
# Architecture: all / non-multiarch packages, "foo:amd64" for Multi-Arch: same.
installed_set() {
  dpkg-query -W -f='${db:Status-Status} ${binary:Package}\n' 2>/dev/null |
    awk '$1 == "installed" { print $2 }'
}

missing_pkgs() {
  local -A have=()
  local n p
  while read -r n; do have[$n]=1; done < <(installed_set)
  for p in "${wanted[@]}"; do
    if [[ $p == *:* ]]; then
      [[ -n ${have[$p]:-} ]] || echo "$p"
    else
      [[ -n ${have[$p]:-} || -n ${have[$p:$native_arch]:-} ]] || echo "$p"
    fi
  done
}

need_update=0
if [[ $want_cross == 1 ]]; then
  foreign=" $(dpkg --print-foreign-architectures | tr '\n' ' ') "
  for a in "${CROSS_ARCHES[@]}"; do
    if [[ $a != "$native_arch" && $foreign != *" $a "* ]]; then
      log "adding dpkg architecture $a"
      "${SUDO[@]}" dpkg --add-architecture "$a"
      need_update=1
    fi
  done
fi

mapfile -t missing < <(missing_pkgs)
if [[ ${#missing[@]} == 0 && $need_update == 0 ]]; then
  log "all ${#wanted[@]} packages already installed"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
APT_OPTS=(-y -q -o DPkg::Lock::Timeout=600
          -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold)

log "apt-get update"
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get -q -o DPkg::Lock::Timeout=600 update

if [[ ${#missing[@]} -gt 0 ]]; then
  log "installing ${#missing[@]} package(s): ${missing[*]}"
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install "${APT_OPTS[@]}" --no-install-recommends "${missing[@]}"
fi

mapfile -t still < <(missing_pkgs)
if [[ ${#still[@]} -gt 0 ]]; then
  echo "install-deps.sh: still missing after apt-get install: ${still[*]}" >&2
  exit 1
fi
log "done: all ${#wanted[@]} packages installed"
