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
  # The simulated car park, the parking server and one car agent per car,
  # each its own process, on a private DDS domain over loopback, in
  # lockstep. Arguments go to avp_world (see avp_world --help); --cars N
  # also decides how many car agents start.
  local map="$ROOT/deploy/maps/default.textproto" cars=1 args=("$@")
  for ((i = 0; i < ${#args[@]}; ++i)); do
    case "${args[i]}" in
      --map) map=${args[i + 1]:-} ;;
      --map=*) map=${args[i]#--map=} ;;
      --cars) cars=${args[i + 1]:-1} ;;
      --cars=*) cars=${args[i]#--cars=} ;;
      -h|--help)
        echo "usage: deploy/avp.sh demo [avp_world options]"
        echo "The simulator, the parking server and one car agent per car (--cars N, default 1)."
        "$BUILD_DIR/simulator/avp_world" --help
        return 0 ;;
    esac
  done
  [[ "$cars" =~ ^[0-9]+$ && "$cars" -ge 1 && "$cars" -le 20 ]] || { echo "demo: --cars must be 1..20" >&2; return 64; }
  local domain=${AVP_DEMO_DOMAIN:-90} logs
  logs=$(mktemp -d "${TMPDIR:-/tmp}/avp-demo.XXXXXX")
  "$BUILD_DIR/tools/mapcheck/avp_mapcheck" "$map"
  echo
  echo "AVP demo: the parking server and $cars car agent(s) drive the simulated car park;"
  echo "their logs are in $logs. Progress below is the simulator's."
  DEMO_PIDS=()  # global: the EXIT trap runs after this function has returned
  # Whatever ends the demo (its end, Ctrl-C, a kill), the processes go with it.
  trap 'kill "${DEMO_PIDS[@]}" 2>/dev/null; wait 2>/dev/null' EXIT
  trap 'exit 130' INT TERM
  "$BUILD_DIR/parking_server/parking_server" --domain "$domain" --transport udp-loopback --clock lockstep \
    --map "$map" --state-dir "$logs/state" >"$logs/parking_server.log" 2>&1 &
  DEMO_PIDS+=($!)
  for ((c = 1; c <= cars; ++c)); do
    "$BUILD_DIR/car_agent/car_agent" --domain "$domain" --transport udp-loopback --id "car-$c" ${AVP_DEMO_CAR_ARGS:-} \
      >"$logs/car-$c.log" 2>&1 &
    DEMO_PIDS+=($!)
  done
  "$BUILD_DIR/simulator/avp_world" --domain "$domain" --transport udp-loopback --expect $((cars + 1)) \
    --cars "$cars" --pedestrians 8 --pedestrians-yield --occupied-places 12 --seed 3 --first-arrival 6 \
    --arrival-interval 30 --retrieve-after 10 --duration 240 --progress 10 "${args[@]}"
  local rc=$?
  echo
  for ((c = 1; c <= cars; ++c)); do
    echo "car-$c: $(grep -o 'car-'"$c"': [A-Z_]*\( (.*)\)\?$' "$logs/car-$c.log" | tail -1)"
  done
  return $rc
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
