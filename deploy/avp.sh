#!/usr/bin/env bash
# AVP's one entry point. Each subcommand installs what is missing, configures
# and builds incrementally, then runs.
#
#   deploy/avp.sh demo [ARGS...]   the valet parking demo (see README.md)
#   deploy/avp.sh test             the whole test suite (ctest)
#   deploy/avp.sh build            install and build only
#   deploy/avp.sh mapcheck FILE    check a premises map
#
# Environment: AVP_BUILD_DIR (default build/), AVP_JOBS (default: all cores),
# AVP_SKIP_DEPS=1 to skip the package check.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${AVP_BUILD_DIR:-$ROOT/build}
JOBS=${AVP_JOBS:-$(nproc)}

usage() {
  sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

deps() {
  [[ "${AVP_SKIP_DEPS:-0}" == 1 ]] || "$ROOT/deploy/install-deps.sh"
}

build() {
  deps
  if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
    cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

clean_shm() {
  # kill -9 leaves Fast DDS shared-memory segments behind (DESIGN.md section 6).
  if command -v fastdds >/dev/null 2>&1; then fastdds shm clean >/dev/null 2>&1 || true; fi
}

run_tests() {
  build
  clean_shm
  local status=0
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 300 "$@" || status=$?
  clean_shm
  return "$status"
}

run_demo() {
  build
  # The full valet parking demo (simulator, parking server and car agents) is
  # not built yet: until it is, the demo runs what exists, the simulated car
  # park on its own. Arguments go to avp_world (see avp_world --help).
  local map="$ROOT/deploy/maps/default.textproto" args=("$@")
  for ((i = 0; i < ${#args[@]}; ++i)); do
    case "${args[i]}" in
      --map) map=${args[i + 1]:-} ;;
      --map=*) map=${args[i]#--map=} ;;
      -h|--help)
        echo "usage: deploy/avp.sh demo [avp_world options]"
        echo "Today: the simulated car park alone (no parking server or car agents yet)."
        "$BUILD_DIR/simulator/avp_world" --help
        return 0 ;;
    esac
  done
  echo "AVP demo (preview): the parking server and the car agents are not built yet;"
  echo "this runs the simulated car park alone: pedestrians walk, the first car waits"
  echo "at the drop-off zone for an agent that does not exist yet (it stays braked)."
  echo
  "$BUILD_DIR/tools/mapcheck/avp_mapcheck" "$map"
  echo
  "$BUILD_DIR/simulator/avp_world" --domain "${AVP_DEMO_DOMAIN:-90}" --transport udp-loopback \
    --cars 2 --pedestrians 15 --duration 60 --progress 10 "${args[@]}"
}

cmd=${1:-}
[[ $# -gt 0 ]] && shift
case "$cmd" in
  demo) run_demo "$@" ;;
  test) run_tests "$@" ;;
  build) build ;;
  mapcheck) build; "$BUILD_DIR/tools/mapcheck/avp_mapcheck" "$@" ;;
  deps) deps ;;
  ""|-h|--help|help) usage ;;
  *) echo "avp.sh: unknown command '$cmd'" >&2; usage >&2; exit 64 ;;
esac
