#!/usr/bin/env bash
# The lint pass (docs/building.md#lint):
#   (a) clang-format --dry-run -Werror on every tracked *.cpp / *.hpp (.clang-format)
#   (b) clang-tidy (.clang-tidy, core/.clang-tidy, hal/.clang-tidy) on every translation unit
#       of ours in BUILD_DIR/compile_commands.json (a unity unit as its files, one by one),
#       JT_JOBS in parallel (default 2)
# Both parts always run; the script fails (exit 1) when either finds something.
#
#   scripts/lint.sh [BUILD_DIR]     BUILD_DIR: a configured build (default build/release)
#
# Environment: JT_JOBS=N parallel clang-tidy processes; JT_LINT_FORMAT=0 / JT_LINT_TIDY=0 skip
# one part; JT_LINT_TESTS=1 runs clang-tidy on tests/ too; CLANG_FORMAT / CLANG_TIDY the
# binaries (default clang-format / clang-tidy).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
BUILD=${1:-build/release}
JOBS=${JT_JOBS:-2}
CLANG_FORMAT=${CLANG_FORMAT:-clang-format}
CLANG_TIDY=${CLANG_TIDY:-clang-tidy}
status=0

log() { printf '[lint] %s\n' "$*"; }
need() { command -v "$1" >/dev/null || { echo "lint.sh: $1 not found (scripts/install-deps.sh --host)" >&2; exit 1; }; }

# ---------------------------------------------------------------- (a) clang-format
if [[ ${JT_LINT_FORMAT:-1} != 0 ]]; then
  need "$CLANG_FORMAT"
  start=$SECONDS
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp')
  # One clang-format per file: the names of the files it would change, one a line.
  mapfile -t unformatted < <(printf '%s\0' "${files[@]}" |
    xargs -0 -n 8 -P "$JOBS" sh -c 'for f; do "$0" --dry-run -Werror "$f" >/dev/null 2>&1 || echo "$f"; done' \
      "$CLANG_FORMAT" | sort)
  if ((${#unformatted[@]})); then
    printf '  %s\n' "${unformatted[@]}"
    log "clang-format: ${#unformatted[@]} of ${#files[@]} files are not formatted ($((SECONDS - start)) s)"
    log "  see one: $CLANG_FORMAT --dry-run ${unformatted[0]}; fix all: git ls-files '*.cpp' '*.hpp' | xargs $CLANG_FORMAT -i"
    status=1
  else
    log "clang-format: all ${#files[@]} files formatted ($((SECONDS - start)) s)"
  fi
fi

# ---------------------------------------------------------------- (b) clang-tidy
if [[ ${JT_LINT_TIDY:-1} != 0 ]]; then
  need "$CLANG_TIDY"
  need jq
  db=$BUILD/compile_commands.json
  [[ -f $db ]] || { echo "lint.sh: $db not found: configure $BUILD first (cmake -S . -B $BUILD ...)" >&2; exit 1; }
  build_abs=$(cd "$BUILD" && pwd)
  out=$(mktemp)
  dbdir=$(mktemp -d)
  trap 'rm -rf "$out" "$dbdir"' EXIT
  # A target built as a CMake unity build (firmware/cli) has one database entry per generated
  # unity_N_cxx.cxx, not per source. Check each source it includes on its own, with the unity
  # unit's command (the same flags, the source in place of the unit).
  jq -c '.[]' "$db" | while IFS= read -r entry; do
    file=$(jq -r .file <<<"$entry")
    if [[ $file == */Unity/unity_*_cxx.cxx ]]; then
      sed -n 's/^#include "\(.*\)"$/\1/p' "$file" | while IFS= read -r src; do
        jq -c --arg u "$file" --arg s "$src" '.file = $s | .command |= (split($u) | join($s))' <<<"$entry"
      done
    else
      printf '%s\n' "$entry"
    fi
  done | jq -s . >"$dbdir/compile_commands.json"
  # Our translation units: sources under the repository, not generated into the build tree.
  # A source compiled into several targets (tests/support/*.cpp) is checked once.
  # tests/ only with JT_LINT_TESTS=1: its Eigen- and CppUTest-heavy units would double the time.
  mapfile -t units < <(jq -r '.[].file' "$dbdir/compile_commands.json" | sort -u |
    awk -v root="$ROOT/" -v build="$build_abs/" -v tests="${JT_LINT_TESTS:-0}" \
      'index($0, root) == 1 && index($0, build) != 1 && (tests == 1 || index($0, root "tests/") != 1)')
  ((${#units[@]})) || { echo "lint.sh: no translation unit of $ROOT in $db" >&2; exit 1; }
  start=$SECONDS
  # -Wno-unknown-warning-option: the database holds GCC's flags; clang's own warnings are not
  # part of this pass (the compilers' -Werror builds cover them).
  if printf '%s\0' "${units[@]}" |
    xargs -0 -n 1 -P "$JOBS" "$CLANG_TIDY" -p "$dbdir" --quiet \
      --extra-arg=-Wno-unknown-warning-option --extra-arg=-Wno-everything >"$out" 2>&1; then
    log "clang-tidy: ${#units[@]} translation units clean ($((SECONDS - start)) s)"
  else
    # clang-tidy prints "N warnings generated." for suppressed (non-ours) diagnostics: drop them.
    grep -vE '^[0-9]+ (warning|error)s? (and [0-9]+ (warning|error)s? )?generated\.$' "$out" || true
    n=$(grep -cE '(warning|error): .*\[[a-z0-9.,-]+\]$' "$out" || true)
    log "clang-tidy: $n finding(s) in ${#units[@]} translation units ($((SECONDS - start)) s)"
    status=1
  fi
fi

exit "$status"
