#!/usr/bin/env bash
# The whole system as separate processes over DDS (deploy/run_valet.sh),
# judged by the world's summary JSON and the processes' logs.
#
#   valet_system_test.sh MODE BUILD_DIR SOURCE_DIR DOMAIN
#
#   loopback     3 cars among 10 pedestrians over loopback: every car parked
#                and retrieved, no collision, no place given twice, at least
#                3 pedestrians within 5 m of a moving car.
#   netns        the same with the world, the server and each car in its own
#                network namespace, joined by veth pairs and a bridge; RTPS
#                traffic must have crossed every veth link. Exit 77 (skipped)
#                when the kernel or the user may not make namespaces.
#   kill-car     car-2's agent killed (SIGKILL) while it drives: its car stops
#                on the command timeout, the server marks it unresponsive,
#                the other cars finish.
#   kill-server  the parking server killed (SIGKILL) mid-run and restarted
#                from its journal: every car keeps its place and finishes.
#
# A failed run's directory stays: the processes' logs, the world's output,
# its summary, picture and recording (ground truth every 0.1 s, the scans,
# the car park's detections, the collisions: about 55 kB per simulated
# second, 26 MB for a 477 s netns run).
set -euo pipefail

mode=$1 build=$2 src=$3 domain=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/avp-system-$mode.XXXXXX")
logs=$work/logs
cars=3
world_args=(--seed 3 --pedestrians 10 --pedestrians-yield --occupied-places 12 --first-arrival 6
  --arrival-interval 30 --retrieve-after 10 --progress 10 --until-done --strict
  --summary-json "$work/summary.json" --picture "$work/run.svg" --record "$work/recording.pb")
# Debug logs (a trace every 2 s per car): a failed run says why its cars did what they did.
launcher_args=(--bin "$build" --logs "$logs" --cars "$cars" --domain "$domain" --car-args "--log-level debug")
duration=1500  # simulated s: passing runs took 346-853 (2026-12-19)

fail() {
  echo "FAIL: $*"
  echo "--- world output (tail)"; tail -40 "$work/world.out" 2>/dev/null || true
  echo "--- logs in $logs; who was where: $build/tools/recording/avp_recording $work/recording.pb --near car-N --from S --to S"
  exit 1
}

# `json EXPR`: a Python expression over the summary `s`, printed.
json() { python3 -c "import json,sys; s=json.load(open('$work/summary.json')); print($1)"; }

check_summary() {
  local expect_failed=$1
  [[ -f "$work/summary.json" ]] || fail "no summary written"
  echo "summary: $(cat "$work/summary.json")"
  [[ $(json 's["collisions"]') == 0 ]] || fail "collisions: $(json 's["incidents"]')"
  [[ $(json 's["double_assignments"]') == 0 ]] || fail "a place was given twice: $(json 's["incidents"]')"
  [[ $(json '",".join(s["failed_cars"])') == "$expect_failed" ]] ||
    fail "cars that did not complete: '$(json '",".join(s["failed_cars"])')' (expected '$expect_failed')"
}

run_system() {
  # The world's stdout to a file; the launcher's exit status returned.
  local status=0
  timeout --signal=TERM 2100 "$src/deploy/run_valet.sh" "${launcher_args[@]}" -- "${world_args[@]}" \
    --duration "$duration" >"$work/world.out" 2>&1 || status=$?
  return $status
}

# Waits (up to $2 wall seconds) until the world's progress shows $1.
await_progress() {
  local pattern=$1 limit=$2
  for ((i = 0; i < limit * 2; ++i)); do
    grep -qE "$pattern" "$work/world.out" 2>/dev/null && return 0
    sleep 0.5
  done
  fail "'$pattern' not seen in $limit s"
}

# Waits (up to $2 wall seconds) until car $1 moves with its whole body
# within 0.6 m of the place it was given (the world's progress: its line
# says "in PLACE" or, at rest, "parked in PLACE" without "(body out of its
# lines)"; the referee's table "MANOEUVRING PLACE"), or, when it said PARKED
# before it was seen so (it can square up and say PARKED within the second
# between two progress lines), as it drives out of it when summoned
# ("DRIVING PLACE" after "PARKED").
await_in_own_place() {
  local car=$1 limit=$2
  for ((i = 0; i < limit * 10; ++i)); do
    awk -v car="$car" '
      /^t=/ { inside = ""
              if (match($0, car " \\([^)]*\\) -?[0-9.]+ m/s (parked )?in [A-Z0-9]+") &&
                  substr($0, RSTART + RLENGTH, 6) != " (body") {
                n = split(substr($0, RSTART, RLENGTH), w, " "); inside = w[n] } }
      $1 == car && $2 == "PARKED" { parked = 1 }
      $1 == car && ($2 == "MANOEUVRING" || ($2 == "DRIVING" && parked)) && inside != "" && $3 == inside { found = 1; exit }
      END { exit !found }' "$work/world.out" 2>/dev/null && return 0
    sleep 0.1
  done
  fail "$car was not seen inside its place, driving into it or out of it, in $limit s"
}

pid_of() { awk -v n="$1" '$1 == n { print $2 }' "$logs/pids" | tail -1; }

case "$mode" in
  loopback)
    status=0
    run_system || status=$?
    check_summary ""
    ((status == 0)) || fail "the world exited $status"
    near=$(json 's["pedestrians_near_moving_cars"]')
    ((near >= 3)) || fail "only $near pedestrians came within 5 m of a moving car (at least 3 wanted)"
    ;;

  netns)
    [[ $EUID -eq 0 ]] || { echo "SKIPPED: network namespaces need root"; exit 77; }
    prefix="avp$domain"
    names=(server world)
    for ((c = 1; c <= cars; ++c)); do names+=("car-$c"); done
    # shellcheck source=../../deploy/netns.sh
    source "$src/deploy/netns.sh"
    trap 'avp_netns_down "$prefix" "${names[@]}"' EXIT
    if ! avp_netns_up "$prefix" "10.77.$domain" "${names[@]}" 2>"$work/netns.err"; then
      echo "SKIPPED: the kernel refuses network namespaces: $(cat "$work/netns.err")"
      exit 77
    fi
    launcher_args+=(--netns "$prefix" --transport udp-lan)
    status=0
    run_system || status=$?
    check_summary ""
    ((status == 0)) || fail "the world exited $status"
    k=1
    for n in "${names[@]}"; do
      read -r rx tx < <(avp_netns_bytes "$prefix" "$k")
      echo "veth of $n: $rx bytes from it, $tx bytes to it"
      ((rx > 100000 && tx > 100000)) || fail "too little traffic crossed the veth of $n ($rx / $tx bytes)"
      k=$((k + 1))
    done
    ;;

  kill-car)
    # Killed as it drives into its place (or out of it), its whole body
    # within 0.6 m of the place's lines: it stands there like a badly
    # parked car. Killed where it first drives (at the drop-off's exit, or
    # backing out across the aisle from other places) it walls the others
    # in, and nothing gets past that but a tow truck: in one run the next
    # car could not even arrive.
    world_args+=(--progress 1)
    run_system &
    runner=$!
    await_in_own_place car-2 600
    # The world (the clock, in lockstep) held while the agent is killed: it
    # dies where it was seen, not seconds later, parked.
    world=$(pgrep -f -- "simulator/avp_world --domain $domain " | head -1)
    [[ -n "$world" ]] || fail "no world process found"
    victim=$(pid_of car-2)
    echo "killing car-2's agent (pid $victim), the world (pid $world) held meanwhile"
    kill -STOP "$world"
    kill -KILL "$victim"
    kill -CONT "$world"
    status=0
    wait "$runner" || status=$?
    grep -qE "car-2 \([^)]*\) -?0\.0 m/s( (parked )?in [A-Z0-9]+( \(body out of its lines\))?)? \[no command\]" "$work/world.out" ||
      fail "car-2 was not seen standing on its command timeout"
    grep -qi "car-2.*unresponsive\|unresponsive.*car-2" "$logs/parking_server.log" ||
      fail "the server did not mark car-2 unresponsive"
    check_summary "car-2"
    ;;

  kill-server)
    run_system &
    runner=$!
    await_progress "car-2 +DRIVING" 600
    victim=$(pid_of parking_server)
    echo "killing the parking server (pid $victim) and starting it again"
    kill -KILL "$victim"
    sleep 1
    eval "$(cat "$logs/server.cmd")" >>"$logs/parking_server.log" 2>&1 &
    status=0
    wait "$runner" || status=$?
    grep -q "state restored" "$logs/parking_server.log" || fail "the restarted server did not restore its state"
    check_summary ""
    ((status == 0)) || fail "the world exited $status"
    ;;

  *)
    echo "unknown mode '$mode'" >&2
    exit 64
    ;;
esac
echo "PASS ($mode): $(json '"%d cars retrieved, %.0f s simulated in %.0f s" % (s["retrieved"], s["sim_s"], s["wall_s"])')"
rm -rf "$work"
