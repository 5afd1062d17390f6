# Testbed image: Debian 12, built with the same set-up script as a bare machine.
#   docker build -f docker/Dockerfile -t hil-testbed .
#   docker run --rm hil-testbed hil run config/scenarios/two_wheel_damping.yaml --out /tmp/run
#   docker run --rm -p 8080:8080 hil-testbed hil run config/scenarios/two_wheel_damping.yaml \
#     --out /tmp/run --dashboard 0.0.0.0:8080        # the live dashboard on the host's port 8080
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN ./scripts/bootstrap.sh build

FROM debian:12-slim
RUN apt-get update && apt-get install -y --no-install-recommends \
      libddsc0debian libspdlog1.10 libfmt9 libyaml-cpp0.7 libcpp-httplib0.11 can-utils iproute2 \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/hil
COPY --from=build /src/build/bin/ /opt/hil/bin/
COPY --from=build /src/config/ /opt/hil/config/
ENV PATH=/opt/hil/bin:$PATH
# The live dashboard (hil run --dashboard / hil monitor web), when asked for.
EXPOSE 8080
CMD ["hil", "run", "config/scenarios/two_wheel_damping.yaml", "--out", "/tmp/run"]
