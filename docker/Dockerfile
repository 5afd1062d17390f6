# Testbed image: Debian 12, built with the same set-up script as a bare machine.
#   docker build -f docker/Dockerfile -t hil-testbed .
#   docker run --rm hil-testbed                      # the default scenario, one container
#   docker compose -f docker/compose.yaml up         # one container per node (docker/README.md)
# The build downloads Debian packages only (bootstrap.sh's list in the build stage, the runtime
# libraries below in the runtime stage).

FROM debian:12 AS build
# Built where the runtime stage puts it: the launcher looks for config/ and scripts/ under the
# source directory compiled into it (HIL_SOURCE_DIR), so that is /opt/hil in both stages.
WORKDIR /opt/hil
# The sources only, not the context's build or out directories.
COPY CMakeLists.txt ./
COPY cmake/ cmake/
COPY idl/ idl/
COPY bus/ bus/
COPY nodes/ nodes/
COPY tests/ tests/
COPY config/ config/
COPY scripts/ scripts/
RUN ./scripts/bootstrap.sh build

FROM debian:12-slim
# The shared libraries of the binaries (and, through libddsc0debian, the DDS Security plugins),
# openssl for scripts/dds-security, can-utils and iproute2 for SocketCAN work inside a container.
# No gnuplot: runs here pass --no-plots; plot a run's out dir with scripts/plot-run elsewhere.
RUN apt-get update && apt-get install -y --no-install-recommends \
      libddsc0debian libspdlog1.10 libfmt9 libyaml-cpp0.7 libcpp-httplib0.11 \
      openssl can-utils iproute2 \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/hil
COPY --from=build /opt/hil/build/bin/hil* /opt/hil/bin/
COPY --from=build /opt/hil/config/ /opt/hil/config/
COPY --from=build /opt/hil/scripts/dds-security /opt/hil/scripts/plot-run /opt/hil/scripts/
COPY docker/hosts.yaml /opt/hil/docker/hosts.yaml
ENV PATH=/opt/hil/bin:/opt/hil/scripts:$PATH \
    HIL_CONFIG_DIR=/opt/hil/config
# The live dashboard (hil run --dashboard / hil monitor web), when asked for.
EXPOSE 8080
CMD ["hil", "run", "config/scenarios/two_wheel_damping.yaml", "--out", "/opt/hil/out/two_wheel_damping", "--no-plots"]
