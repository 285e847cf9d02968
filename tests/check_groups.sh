#!/usr/bin/env bash
# Every CppUTest TEST_GROUP is run by ctest: cmake/JumptrackTesting.cmake registers one ctest
# test per name in the GROUPS / LONG_GROUPS of a jt_add_cpputest() call, so a group that is
# not listed never runs (a test that cannot fail) and a listed name without a group runs
# nothing. Checks, for every jt_add_cpputest() in tests/*/CMakeLists.txt, that the groups
# defined in its SOURCES are exactly its GROUPS + LONG_GROUPS + NOT_EMULATED_GROUPS, and that
# every tests/**/*.cpp defining a group is in some SOURCES list. docs/building.md#tests-that-need-the-shared-data.
#   tests/check_groups.sh [SOURCE_DIR]      (default: the repository this script is in)
set -euo pipefail
ROOT=${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}
cd "$ROOT"

errors=0
err() { echo "check_groups: $*" >&2; errors=$((errors + 1)); }

# The groups a source file defines: TEST_GROUP(name) and TEST_GROUP_BASE(name, base).
groups_of() { grep -ohE '^[[:space:]]*TEST_GROUP(_BASE)?\([[:space:]]*[A-Za-z0-9_]+' "$@" |
  sed -E 's/.*\([[:space:]]*//' | sort -u; }

# One line per jt_add_cpputest() call: "DIR|NAME|SOURCES...|GROUPS and LONG_GROUPS...".
calls() {
  local f
  for f in tests/*/CMakeLists.txt; do
    sed -e 's/#.*//' "$f" | tr '\n' ' ' | grep -oE 'jt_add_cpputest\([^)]*\)' |
      sed -E 's/^jt_add_cpputest\(//; s/\)$//' |
      awk -v dir="$(dirname "$f")" '{
        name = ""; src = ""; grp = ""; key = ""
        for (i = 1; i <= NF; i++) {
          if ($i ~ /^(NAME|SOURCES|LIBS|GROUPS|LONG_GROUPS|NOT_EMULATED_GROUPS)$/) { key = $i; continue }
          if (key == "NAME") name = $i
          else if (key == "SOURCES") src = src " " $i
          else if (key ~ /GROUPS$/) grp = grp " " $i
        }
        print dir "|" name "|" src "|" grp
      }' || true  # a CMakeLists.txt without jt_add_cpputest()
  done
}

declare -A compiled=()
n_calls=0 n_groups=0
while IFS='|' read -r dir name srcs grps; do
  n_calls=$((n_calls + 1))
  files=()
  for s in $srcs; do
    [[ $s == *.cpp ]] || continue
    [[ -f $dir/$s ]] || { err "$name: source $dir/$s not found"; continue; }
    files+=("$dir/$s")
    compiled[$dir/$s]=1
  done
  defined=$( ((${#files[@]})) && groups_of "${files[@]}" || true)
  listed=$(tr ' ' '\n' <<< "$grps" | sed '/^$/d' | sort)
  dups=$(uniq -d <<< "$listed")
  [[ -z $dups ]] || err "$name ($dir/CMakeLists.txt): listed twice: $(echo $dups)"
  listed=$(sort -u <<< "$listed")
  n_groups=$((n_groups + $(sed '/^$/d' <<< "$listed" | wc -l)))
  missing=$(comm -23 <(echo "$defined") <(echo "$listed") | sed '/^$/d')
  extra=$(comm -13 <(echo "$defined") <(echo "$listed") | sed '/^$/d')
  [[ -z $missing ]] ||
    err "$name ($dir/CMakeLists.txt): never run, add to GROUPS, LONG_GROUPS or NOT_EMULATED_GROUPS: $(echo $missing)"
  [[ -z $extra ]] ||
    err "$name ($dir/CMakeLists.txt): listed but no TEST_GROUP in its SOURCES: $(echo $extra)"
done < <(calls)

((n_calls > 0)) || err "no jt_add_cpputest() call found in tests/*/CMakeLists.txt"

# A file that defines groups but is compiled into no test binary.
while IFS= read -r f; do
  [[ -n ${compiled[$f]:-} ]] ||
    err "$f defines $(groups_of "$f" | tr '\n' ' ')but is in no SOURCES list"
done < <(grep -rlE '^[[:space:]]*TEST_GROUP(_BASE)?\(' tests --include='*.cpp' | sort)

if ((errors)); then
  echo "check_groups: $errors problem(s)" >&2
  exit 1
fi
echo "check_groups: $n_groups groups in $n_calls test binaries, every TEST_GROUP registered"
