#!/usr/bin/env bash
# AVP's one entry point. Each subcommand installs what is missing, configures
# and builds incrementally, then runs.
#
#   deploy/avp.sh demo [ARGS...]   the valet parking demo (see deploy/README.md)
#   deploy/avp.sh test [CTEST ARGS...]  the whole test suite (ctest), the
#                                  system tests (label `system`), then `sanitize`
#   deploy/avp.sh system-test [MODE...]  only the end-to-end runs of the whole
#                                  system, one by one, with their output:
#                                  loopback netns kill-car kill-server (deploy/README.md)
#   deploy/avp.sh sanitize         the DDS process tests built with ThreadSanitizer
#                                  in build-tsan/ (docs/testing.md); fails on a report
#   deploy/avp.sh build            install and build only
#   deploy/avp.sh mapcheck FILE    check a premises map
# Environment: AVP_BUILD_DIR (default build/), AVP_JOBS (default: all cores),
# AVP_SKIP_DEPS=1 to skip the package check.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${AVP_BUILD_DIR:-$ROOT/build}
JOBS=${AVP_JOBS:-$(nproc)}

usage() {
  sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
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
  # kill -9 leaves Fast DDS shared-memory segments behind.
  if command -v fastdds >/dev/null 2>&1; then fastdds shm clean >/dev/null 2>&1 || true; fi
}

run_tests() {
  build
  clean_shm
  local status=0
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 300 -LE system "$@" || status=$?
  # Then the whole system end to end (the `system` label, 2-15 min each),
  # by themselves: the car agents' plans are cut by their cycles' wall
  # guard when the machine is loaded, and a loaded run behaves differently.
  # Two at once on two cores is fine: each run keeps about one core busy
  # (the one car that drives at a time). One that fails is run once more
  # (its failure and logs still shown): 5 processes in lockstep are not
  # bit-reproducible, and a rare slow run should not fail the suite alone.
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" -L system --repeat until-pass:2 "$@" || status=$?
  clean_shm
  # Last, the process tests again under ThreadSanitizer, in their own tree.
  run_sanitize || status=$?
  return "$status"
}

demo_usage() {
  cat <<'USAGE'
usage: deploy/avp.sh demo [--cars N] [--map FILE] [--seed S] [--clock lockstep|real]
                          [--summary-json FILE] [avp_world options...]

The valet parking demo: avp_world (the simulated car park with pedestrians),
parking_server and one car_agent per car, each its own process, on a private
DDS domain (AVP_DEMO_DOMAIN, default 90) over loopback. Each car arrives at
the drop-off zone, is given a place, parks, and 10 s later is summoned back
to the pick-up zone, where its driver takes it away. Progress every 10
simulated seconds; at the end a summary, a JSON summary, a recording and an
SVG picture of everyone's paths. Exits 3 when a car did not complete its
mission, a collision happened or a place was given twice.

  --cars N             cars, one car agent each (default 4, at most 20)
  --map FILE           premises map (default deploy/maps/default.textproto)
  --seed S             seed of every random source (default 3)
  --clock MODE         lockstep (default: the world owns time, reproducible
                       load) or real (wall-clock time)
  --summary-json FILE  also write the summary there (it is always in the log
                       directory)
Other options go to avp_world (its --help follows), e.g. --pedestrians 20,
--duration S (simulated seconds before giving up), --pedestrians-yield is on.
Environment: AVP_DEMO_CAR_ARGS, AVP_DEMO_SERVER_ARGS (extra car_agent, parking_server options).
USAGE
}

run_demo() {
  build
  local map="$ROOT/deploy/maps/default.textproto" cars=4 seed=3 clock=lockstep summary="" duration="" world_args=()
  while (($#)); do
    case "$1" in
      --map) map=${2:?--map needs a file}; shift ;;
      --map=*) map=${1#--map=} ;;
      --cars) cars=${2:?--cars needs a number}; shift ;;
      --cars=*) cars=${1#--cars=} ;;
      --seed) seed=${2:?--seed needs a number}; shift ;;
      --seed=*) seed=${1#--seed=} ;;
      --clock) clock=${2:?--clock needs lockstep or real}; shift ;;
      --clock=*) clock=${1#--clock=} ;;
      --summary-json) summary=${2:?--summary-json needs a file}; shift ;;
      --summary-json=*) summary=${1#--summary-json=} ;;
      --duration) duration=${2:?--duration needs seconds}; shift ;;
      --duration=*) duration=${1#--duration=} ;;
      -h|--help) demo_usage; echo; "$BUILD_DIR/simulator/avp_world" --help; return 0 ;;
      *) world_args+=("$1") ;;
    esac
    shift
  done
  [[ "$cars" =~ ^[0-9]+$ && "$cars" -ge 1 && "$cars" -le 20 ]] || { echo "demo: --cars must be 1..20" >&2; return 64; }
  [[ "$clock" == lockstep || "$clock" == real ]] || { echo "demo: --clock must be lockstep or real" >&2; return 64; }
  [[ "$seed" =~ ^[0-9]+$ ]] || { echo "demo: --seed must be a non-negative integer" >&2; return 64; }
  # Enough simulated time for every car to arrive 30 s apart, park and come back.
  # One car drives at a time (the server's traffic control): 2-5 minutes
  # each; the run ends when the last is back.
  duration=${duration:-$((300 + 300 * cars))}
  local domain=${AVP_DEMO_DOMAIN:-90} logs
  logs=$(mktemp -d "${TMPDIR:-/tmp}/avp-demo.XXXXXX")
  "$BUILD_DIR/tools/mapcheck/avp_mapcheck" "$map"
  echo
  echo "AVP demo: $cars car(s), seed $seed, $clock clock; logs, recording, summary and picture in $logs"
  local rc=0
  "$ROOT/deploy/run_valet.sh" --bin "$BUILD_DIR" --logs "$logs" --cars "$cars" --domain "$domain" --clock "$clock" \
    --map "$map" --car-args "${AVP_DEMO_CAR_ARGS:-}" --server-args "${AVP_DEMO_SERVER_ARGS:-}" -- \
    --seed "$seed" --pedestrians 10 --pedestrians-yield --occupied-places 12 \
    --first-arrival 6 --arrival-interval 30 --retrieve-after 10 --duration "$duration" --progress 10 \
    --until-done --strict --record "$logs/recording.pb" --picture "$logs/run.svg" \
    --summary-json "$logs/summary.json" "${world_args[@]}" || rc=$?
  [[ -n "$summary" && -f "$logs/summary.json" ]] && cp "$logs/summary.json" "$summary"
  return $rc
}

# The process tests (label `process`: processes over loopback DDS, the
# readers' threads beside each main loop) built with -fsanitize=thread.
# Every process, the test programs and the ones they start, writes its
# reports to one directory; any report fails the run. The two whole-mission
# car tests are left out: instrumented, the agent plans about ten times
# slower and the world runs at half real time, past their wall-clock
# limits even four times over; the car agent's threads are those of the stop
# test, which runs with its wall-clock limits four times as long
# (AVP_TEST_TIME_SCALE).
run_sanitize() {
  deps
  local dir=${AVP_TSAN_BUILD_DIR:-$ROOT/build-tsan}
  # (Called in an `||` list by run_tests, where `set -e` does not hold: each
  # step says when it fails.)
  cmake -S "$ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAVP_SANITIZE=thread \
    -DAVP_TEST_TIME_SCALE=4 -DAVP_BUILD_BENCHMARKS=OFF >/dev/null || return $?
  cmake --build "$dir" -j "$JOBS" --target avp_dds_process_tests avp_world_process_tests \
    avp_parking_process_tests avp_car_process_tests || return $?
  local reports="$dir/tsan-reports" status=0
  rm -rf "$reports" && mkdir -p "$reports" || return $?
  clean_shm
  TSAN_OPTIONS="log_path=$reports/report second_deadlock_stack=1 suppressions=$ROOT/tests/sanitizers/tsan.supp" \
    ctest --test-dir "$dir" --output-on-failure --no-tests=error -j "$JOBS" -L process \
      -E 'CarAgentProcess\.(ParksAndIsRetrieved|BiasedFixes)' "$@" || status=$?
  clean_shm
  if compgen -G "$reports/report.*" >/dev/null; then
    echo "sanitize: ThreadSanitizer reported in $(ls "$reports" | wc -l) process(es):" >&2
    cat "$reports"/report.* >&2
    status=1
  fi
  return "$status"
}

run_system_tests() {
  build
  local modes=("$@") status=0 domain=181
  ((${#modes[@]})) || modes=(loopback netns kill-car kill-server)
  for mode in "${modes[@]}"; do
    echo "== system test: $mode"
    "$ROOT/tests/system/valet_system_test.sh" "$mode" "$BUILD_DIR" "$ROOT" "$domain" || status=$?
    domain=$((domain + 1))
  done
  return $status
}

cmd=${1:-}
[[ $# -gt 0 ]] && shift
case "$cmd" in
  demo) run_demo "$@" ;;
  test) run_tests "$@" ;;
  system-test) run_system_tests "$@" ;;
  sanitize) run_sanitize "$@" ;;
  build) build ;;
  mapcheck) build; "$BUILD_DIR/tools/mapcheck/avp_mapcheck" "$@" ;;
  deps) deps ;;
  ""|-h|--help|help) usage ;;
  *) echo "avp.sh: unknown command '$cmd'" >&2; usage >&2; exit 64 ;;
esac
