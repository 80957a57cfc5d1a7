#!/usr/bin/env bash
# Starts the whole valet parking system: the parking server and one car
# agent per car in the background, then the simulated world in the
# foreground; returns the world's exit status, and stops the others however
# it ends. Used by `deploy/avp.sh demo` and by the system tests.
#
#   deploy/run_valet.sh --bin BUILD_DIR --logs DIR [options] [-- avp_world options]
#
#   --cars N          car agents car-1..car-N (default 4)
#   --domain N        DDS domain (default 90)
#   --clock MODE      lockstep (default) or real
#   --map FILE        premises map (default: the world's and server's default)
#   --transport T     udp-loopback (default), udp-lan or default
#   --netns PREFIX    run each process in its own network namespace
#                     PREFIX-server, PREFIX-world, PREFIX-car-K (made by the
#                     caller; needs root)
#   --car-args "..."  extra car_agent options
#   --server-args "..." extra parking_server options
#
# In DIR: parking_server.log, car-K.log, pids ("name pid" per line, for
# tests that kill a process), server.cmd (the server's command line, to
# restart it), state/ (the server's journal).
set -euo pipefail

bin="" logs="" cars=4 domain=90 clock=lockstep map="" transport=udp-loopback netns="" car_args="" server_args=""
while (($#)); do
  case "$1" in
    --bin) bin=$2; shift ;;
    --logs) logs=$2; shift ;;
    --cars) cars=$2; shift ;;
    --domain) domain=$2; shift ;;
    --clock) clock=$2; shift ;;
    --map) map=$2; shift ;;
    --transport) transport=$2; shift ;;
    --netns) netns=$2; shift ;;
    --car-args) car_args=$2; shift ;;
    --server-args) server_args=$2; shift ;;
    --) shift; break ;;
    *) echo "run_valet: unknown option '$1'" >&2; exit 64 ;;
  esac
  shift
done
[[ -n "$bin" && -n "$logs" ]] || { echo "run_valet: --bin and --logs are required" >&2; exit 64; }
[[ "$cars" =~ ^[0-9]+$ && "$cars" -ge 1 ]] || { echo "run_valet: --cars must be a positive number" >&2; exit 64; }
mkdir -p "$logs"
: >"$logs/pids"

# `run_in NAME CMD...`: becomes CMD, in namespace PREFIX-NAME or here. Run
# in a subshell (`&` or `( )`), so that the pid recorded is the process's
# own: the tests kill it by that pid, and the benchmark reads its CPU time.
run_in() {
  local name=$1
  shift
  if [[ -n "$netns" ]]; then
    exec ip netns exec "$netns-$name" "$@"
  else
    exec "$@"
  fi
}

PIDS=()
cleanup() {
  ((${#PIDS[@]})) && kill "${PIDS[@]}" 2>/dev/null
  # A restarted server is not in PIDS: every process of this run goes.
  pkill -f -- "--domain $domain --transport $transport" 2>/dev/null || true
  wait 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

common=(--domain "$domain" --transport "$transport" --clock "$clock")
map_args=()
[[ -n "$map" ]] && map_args=(--map "$map")

# shellcheck disable=SC2206  # extra options are words, as typed
server_cmd=("$bin/parking_server/parking_server" "${common[@]}" "${map_args[@]}" --state-dir "$logs/state" $server_args)
printf '%q ' "${server_cmd[@]}" >"$logs/server.cmd"
run_in server "${server_cmd[@]}" >>"$logs/parking_server.log" 2>&1 &
PIDS+=($!)
echo "parking_server $!" >>"$logs/pids"
for ((c = 1; c <= cars; ++c)); do
  # shellcheck disable=SC2086  # car_args is a list of options
  run_in "car-$c" "$bin/car_agent/car_agent" "${common[@]}" --id "car-$c" $car_args >"$logs/car-$c.log" 2>&1 &
  PIDS+=($!)
  echo "car-$c $!" >>"$logs/pids"
done
expect=()
[[ "$clock" == lockstep ]] && expect=(--expect $((cars + 1)))
status=0
(run_in world "$bin/simulator/avp_world" "${common[@]}" "${map_args[@]}" "${expect[@]}" --cars "$cars" "$@") || status=$?
exit $status
