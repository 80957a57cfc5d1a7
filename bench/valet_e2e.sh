#!/usr/bin/env bash
# End to end: N cars parked and retrieved by the whole system (world, parking
# server, one car agent per car, separate processes over DDS, lockstep), and
# what it cost. Prints one JSON object on stdout; progress on stderr.
#
#   bench/valet_e2e.sh [options]
#
#   --cars N          cars (default 10)
#   --seed S          the world's seed (default 3)
#   --pedestrians P   walkers at any time (default 10)
#   --duration S      simulated seconds before giving up (default 240 + 180 N)
#   --domain D        DDS domain (default 170)
#   --bin DIR         build directory (default build/ beside this script)
#   --map FILE        premises map (default: the default map)
#   --netns / --no-netns
#                     each process in its own network namespace on a bridge,
#                     UDP, so that every car's DDS bytes are counted on its
#                     veth (default when root); without, no byte counts
#   --logs DIR        keep the run's logs there (default: a temporary
#                     directory, removed after a successful run; a run with
#                     a collision or a car not retrieved keeps it, with the
#                     recording, and says where)
#
# Reported: the world's summary (parked, retrieved, collisions, wall_s, sim_s,
# cars_per_hour) and per car the time in the system; CPU seconds of each
# process (user + system, sampled from /proc every second while it runs) and
# per simulated second; DDS bytes per car (both directions of its veth) per
# simulated and per wall second. Medians over the cars.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cars=10 seed=3 pedestrians=10 duration="" domain=170 bin=$root/build map="" logs="" keep=0
netns=auto
usage() { sed -n '2,25p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while (($#)); do
  case "$1" in
    --cars) cars=$2; shift ;;
    --seed) seed=$2; shift ;;
    --pedestrians) pedestrians=$2; shift ;;
    --duration) duration=$2; shift ;;
    --domain) domain=$2; shift ;;
    --bin) bin=$2; shift ;;
    --map) map=$2; shift ;;
    --netns) netns=1 ;;
    --no-netns) netns=0 ;;
    --logs) logs=$2; keep=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "valet_e2e: unknown option '$1' (--help lists them)" >&2; exit 64 ;;
  esac
  shift
done
for v in cars seed pedestrians domain; do
  [[ "${!v}" =~ ^[0-9]+$ ]] || { echo "valet_e2e: --$v must be a non-negative integer, not '${!v}'" >&2; exit 64; }
done
((cars >= 1 && cars <= 20)) || { echo "valet_e2e: --cars must be 1..20" >&2; exit 64; }
((domain <= 232)) || { echo "valet_e2e: --domain must be 0..232" >&2; exit 64; }
[[ -x "$bin/simulator/avp_world" ]] || { echo "valet_e2e: no build in '$bin' (build first, or give --bin)" >&2; exit 66; }
duration=${duration:-$((240 + 180 * cars))}
[[ "$netns" == auto ]] && netns=$([[ $EUID -eq 0 ]] && echo 1 || echo 0)
if ((netns)) && [[ $EUID -ne 0 ]]; then
  echo "valet_e2e: --netns needs root (or give --no-netns: no byte counts then)" >&2
  exit 64
fi

if [[ -z "$logs" ]]; then logs=$(mktemp -d "${TMPDIR:-/tmp}/avp-e2e.XXXXXX"); fi
mkdir -p "$logs/cpu"
names=(server world)
for ((c = 1; c <= cars; ++c)); do names+=("car-$c"); done
prefix="avpb$domain"
sampler=""
finish() {
  [[ -n "$sampler" ]] && kill "$sampler" 2>/dev/null
  ((netns)) && avp_netns_down "$prefix" "${names[@]}"
  ((keep)) || rm -rf "$logs"
}
trap finish EXIT
trap 'exit 130' INT
trap 'exit 143' TERM  # so that the namespaces go on a timeout too

launcher=(--bin "$bin" --logs "$logs" --cars "$cars" --domain "$domain")
[[ -n "$map" ]] && launcher+=(--map "$map")
if ((netns)); then
  # shellcheck source=../deploy/netns.sh
  source "$root/deploy/netns.sh"
  avp_netns_down "$prefix" "${names[@]}"
  avp_netns_up "$prefix" "10.78.$domain" "${names[@]}" ||
    { echo "valet_e2e: the kernel refuses network namespaces (give --no-netns)" >&2; exit 69; }
  launcher+=(--netns "$prefix" --transport udp-lan)
fi

# CPU time of every process of the run, its last reading kept per name (the
# world is found by its command line: the launcher runs it in the foreground).
sample_cpu() {
  local hz pid name ticks
  hz=$(getconf CLK_TCK)
  while sleep 1; do
    while read -r name pid; do
      ticks=$(awk '{ print $14 + $15 }' "/proc/$pid/stat" 2>/dev/null) || continue
      echo "$ticks $hz" >"$logs/cpu/$name"
    done < <(cat "$logs/pids" 2>/dev/null; pgrep -f -- "avp_world --domain $domain " | sed 's/^/world /')
  done
}
sample_cpu &
sampler=$!

echo "valet_e2e: $cars cars, seed $seed, $pedestrians pedestrians, up to $duration simulated s; logs in $logs" >&2
status=0
"$root/deploy/run_valet.sh" "${launcher[@]}" -- --seed "$seed" --pedestrians "$pedestrians" --pedestrians-yield \
  --occupied-places 12 --first-arrival 6 --arrival-interval 30 --retrieve-after 10 --duration "$duration" \
  --progress 30 --until-done --summary-json "$logs/summary.json" --picture "$logs/run.svg" \
  --record "$logs/recording.pb" >"$logs/world.out" 2>&1 ||
  status=$?
kill "$sampler" 2>/dev/null && wait "$sampler" 2>/dev/null || true
sampler=""
[[ -f "$logs/summary.json" ]] || { echo "valet_e2e: the world wrote no summary (exit $status); see $logs/world.out" >&2; keep=1; exit 1; }
# A run that is not a success is read, not retried: its logs and recording stay.
if ! grep -q '"success": true' "$logs/summary.json"; then
  keep=1
  echo "valet_e2e: not a success (a collision, a place given twice or a car not retrieved): logs and recording kept in $logs" >&2
fi

: >"$logs/bytes"
if ((netns)); then
  for k in "${!names[@]}"; do
    echo "${names[$k]} $(avp_netns_bytes "$prefix" $((k + 1)))" >>"$logs/bytes"
  done
fi

python3 - "$logs" "$cars" "$seed" "$pedestrians" "$netns" <<'EOF'
import json, os, statistics, sys

logs, cars, seed, pedestrians, netns = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == "1"
s = json.load(open(os.path.join(logs, "summary.json")))
sim_s, wall_s = s["sim_s"], s["wall_s"]

def median(xs):
    xs = [x for x in xs if x is not None]
    return round(statistics.median(xs), 3) if xs else None

def per_sim_s(x):
    return round(x / sim_s, 4) if x is not None and sim_s > 0 else None

cpu = {}
for name in os.listdir(os.path.join(logs, "cpu")):
    ticks, hz = open(os.path.join(logs, "cpu", name)).read().split()
    cpu[name] = int(float(ticks)) / int(hz)
agents = [cpu.get(f"car-{c}") for c in range(1, cars + 1)]

bytes_by_car = {}
for line in open(os.path.join(logs, "bytes")):
    name, rx, tx = line.split()
    bytes_by_car[name] = int(rx) + int(tx)
car_bytes = [bytes_by_car.get(f"car-{c}") for c in range(1, cars + 1)]

per_car = s["per_car"]
def span(car, a, b):
    return car[b] - car[a] if car[a] is not None and car[b] is not None else None

out = {
    "cars": cars, "seed": seed, "pedestrians": pedestrians,
    "success": s["success"], "parked": s["parked"], "retrieved": s["retrieved"],
    "collisions": s["collisions"], "double_assignments": s["double_assignments"],
    "rejected_messages": s["rejected_messages"],
    "wall_s": wall_s, "sim_s": sim_s, "sim_per_wall": round(sim_s / wall_s, 3) if wall_s > 0 else None,
    "cars_per_hour": s["cars_per_hour"],
    "time_in_system_s_median": median(c["time_in_system_s"] for c in per_car),
    "park_s_median": median(span(c, "arrived_s", "parked_s") for c in per_car),
    "retrieve_s_median": median(span(c, "summoned_s", "retrieved_s") for c in per_car),
    "agent_cpu_s": [round(x, 2) if x is not None else None for x in agents],
    "agent_cpu_s_median": median(agents),
    "agent_cpu_per_sim_s_median": per_sim_s(median(agents)),
    "server_cpu_s": cpu.get("parking_server"), "world_cpu_s": cpu.get("world"),
    "dds_transport": "udp-lan, one network namespace per process" if netns else None,
    "car_dds_bytes": car_bytes if netns else None,
    "car_dds_bytes_per_sim_s_median": per_sim_s(median(car_bytes)) if netns else None,
    "car_dds_bytes_per_wall_s_median": round(median(car_bytes) / wall_s, 1) if netns and wall_s > 0 else None,
    "server_dds_bytes": bytes_by_car.get("server") if netns else None,
}
print(json.dumps(out, indent=2))
EOF
