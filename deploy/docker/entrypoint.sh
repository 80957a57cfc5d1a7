#!/usr/bin/env bash
# The container's entry point: `entrypoint.sh ROLE [ARGS...]` with ROLE one
# of world, parking_server, car_agent. Common settings come from the
# environment (docker-compose.yml sets them):
#   AVP_DOMAIN (DDS domain), AVP_TRANSPORT (udp-lan: no shared memory across
#   containers), AVP_CARS (cars the world schedules), AVP_SEED, AVP_CLOCK.
# A car agent's id is AVP_CAR_ID or, when scaled with
# `docker-compose up --scale car_agent=N`, car-K where K is the container's
# replica number (from the name Docker's DNS gives its address).
set -euo pipefail

role=${1:---help}
[[ $# -gt 0 ]] && shift
cars=${AVP_CARS:-4}
clock=${AVP_CLOCK:-lockstep}

replica_number() {
  # Compose names replicas <project>_<service>_<K> (v1) or <project>-<service>-<K> (v2).
  local address name
  address=$(hostname -i | awk '{print $1}')
  name=$(getent hosts "$address" | awk '{print $2}' | cut -d. -f1)
  [[ "$name" =~ [_-]([0-9]+)$ ]] && echo "${BASH_REMATCH[1]}"
}

case "$role" in
  world)
    exec avp_world --cars "$cars" --expect $((cars + 1)) --clock "$clock" --seed "${AVP_SEED:-3}" \
      --pedestrians 10 --pedestrians-yield --retrieve-after 10 --until-done --strict \
      --startup-timeout 120 --summary-json /avp/out/summary.json --picture /avp/out/run.svg "$@" ;;
  parking_server)
    exec parking_server --clock "$clock" --state-dir /avp/out/state "$@" ;;
  car_agent)
    id=${AVP_CAR_ID:-}
    if [[ -z "$id" ]]; then
      k=$(replica_number || true)
      [[ -n "$k" ]] || { echo "car_agent: cannot tell this container's replica number; set AVP_CAR_ID" >&2; exit 64; }
      id="car-$k"
    fi
    exec car_agent --id "$id" --clock "$clock" "$@" ;;
  -h|--help)
    sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' ;;
  *)
    echo "entrypoint: unknown role '$role' (world, parking_server, car_agent)" >&2
    exit 64 ;;
esac
