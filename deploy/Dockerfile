# AVP in a container: the same install script and build as on a Debian 12
# host. One image serves every service of docker-compose.yml.
#   docker build -f deploy/Dockerfile -t avp .
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /avp
# The install script first, so that the package layer is cached across source changes.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && AVP_SKIP_DEPS=1 deploy/avp.sh build
ENV PATH=/avp/build/simulator:/avp/build/parking_server:/avp/build/car_agent:/avp/build/tools/mapcheck:$PATH
ENTRYPOINT ["/avp/deploy/docker/entrypoint.sh"]
CMD ["--help"]
