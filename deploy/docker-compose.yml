# The valet parking demo in containers: the simulated world, the parking
# server and N car agents on one bridge network, UDP only (shared memory does
# not cross containers), multicast discovery. From the repository root:
#
#   AVP_CARS=4 docker-compose -f deploy/docker-compose.yml up --build --scale car_agent=4
#
# AVP_CARS and the scale must agree: the world schedules AVP_CARS cars and,
# in lockstep, waits for that many agents plus the server. The summary and
# the picture are written to deploy/out/ (summary.json, run.svg).
version: "3.8"

x-avp: &avp
  image: avp:latest
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  environment: &avp-env
    AVP_DOMAIN: "${AVP_DOMAIN:-42}"
    AVP_TRANSPORT: udp-lan
    AVP_CARS: "${AVP_CARS:-4}"
    AVP_CLOCK: "${AVP_CLOCK:-lockstep}"
    AVP_SEED: "${AVP_SEED:-3}"
  networks: [avp]
  init: true  # forwards SIGTERM to the process and reaps it

services:
  world:
    <<: *avp
    command: ["world"]
    volumes: ["./out:/avp/out"]

  parking_server:
    <<: *avp
    command: ["parking_server"]
    volumes: ["./out:/avp/out"]
    restart: on-failure

  car_agent:
    <<: *avp
    command: ["car_agent"]

networks:
  avp:
    driver: bridge
