# wingman's container image: wingman-agent and wingman-monitor (optionally wingman), on Debian
# bookworm.
#
#   docker build -f docker/Dockerfile -t wingman .            (from the repository's root)
#   podman build -f docker/Dockerfile -t wingman .
#   podman build -f docker/Dockerfile --build-arg BASE=localhost/bookworm-base -t wingman .
#   ... --build-arg TARGETS="wingman-agent wingman-monitor wingman"   (the CLI too: ~1 min more)
#
# Two stages: `build` has the compiler, the -dev packages and fastddsgen (with its Java runtime);
# the runtime stage has only the shared libraries the binaries load (checked with ldd) and the
# binaries. Steps are ordered for the layer cache: the package layers come before any source
# is copied, so a change to the sources rebuilds only the compile step and the final COPY.
# BASE must be Debian bookworm (or derived from it): the package names below are bookworm's.
# The build stage runs `npm ci` (web/package-lock.json) for the dashboard's libraries, which are
# embedded into wingman-monitor: it needs the npm registry; the runtime stage needs no Node.
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      g++ cmake ninja-build pkg-config fastddsgen libfastrtps-dev libfastcdr-dev \
      libboost-graph-dev libcli11-dev libeigen3-dev libslicot-dev liblapack-dev \
      libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev nodejs npm \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Only what the targets need (no tests/, bench/, scenarios/).
COPY CMakeLists.txt ./
COPY util util
COPY core core
COPY topology topology
COPY scenario scenario
COPY sim sim
COPY idl idl
COPY web web
COPY agents agents
COPY cli cli
ARG JOBS=2
ARG TARGETS="wingman-agent wingman-monitor"
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DWINGMAN_TESTS=OFF -DWINGMAN_BENCH=OFF \
 && cmake --build build -j "${JOBS}" --target ${TARGETS} \
 && strip build/bin/*

FROM ${BASE}
# The runtime libraries of the binaries (their own dependencies come with them). The CLI needs
# no others (graphviz and gnuplot, for drawings and plots, are left out).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libfastrtps2.9 libboost-graph1.74.0 libyaml-cpp0.7 libspdlog1.10 libslicot0 \
      liblapack3 libgfortran5 \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY --from=build /src/build/bin/ /usr/local/bin/
WORKDIR /wingman
LABEL org.opencontainers.image.title="wingman" \
      org.opencontainers.image.description="wingman-agent and wingman-monitor: one UAV per container over Fast DDS"
CMD ["wingman-agent", "--help"]
