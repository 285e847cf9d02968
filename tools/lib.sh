# Shared by the tools/*.sh scripts (source it after `set -euo pipefail`):
#   tool_setup NAME BUILD_DIR DATA_SUBDIR
# sets repo, jt (BUILD_DIR/firmware/jumptrack; BUILD_DIR defaults to build/release) and data
# (the shared data folder that holds DATA_SUBDIR: $JT_SHARED_DATA_DIR, /work/shared/data or
# ../shared/data). A missing binary or jq is an error (exit 1); missing data is a skip (exit 0).
tool_setup() {
  local name="$1" build="$2" sub="$3" d
  repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  build="${build:-$repo/build/release}"
  jt="$build/firmware/jumptrack"
  if [[ ! -x "$jt" ]]; then
    echo "$name: $jt not found: build it first (cmake --build $build -j2 --target jumptrack)" >&2
    exit 1
  fi
  command -v jq >/dev/null || { echo "$name: needs jq (apt-get install jq)" >&2; exit 1; }
  data=""
  for d in "${JT_SHARED_DATA_DIR:-}" /work/shared/data "$repo/../shared/data"; do
    if [[ -n "$d" && -d "$d/$sub" ]]; then data="$(cd "$d" && pwd)"; break; fi
  done
  if [[ -z "$data" ]]; then
    echo "$name: no shared data with $sub (../shared/data, or set JT_SHARED_DATA_DIR): skipped"
    exit 0
  fi
}
