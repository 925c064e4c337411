# wingman's container image: wingman-agent and wingman-monitor (optionally wingman) and Fast DDS's
# fast-discovery-server, on Debian bookworm.
#
# From the repository's root, after a host build (./build.sh build: its `npm ci` fills
# build/web/vendor with the dashboard's front-end files):
#
#   docker buildx build --build-context web-vendor=build/web/vendor -f docker/Dockerfile -t wingman .
#   podman build --build-context web-vendor=build/web/vendor -f docker/Dockerfile -t wingman .
#   ... --build-arg BASE=localhost/bookworm-base              (a base image made with debootstrap)
#   ... --build-arg TARGETS="wingman-agent wingman-monitor wingman"   (the CLI too: ~1 min more)
#
# Two stages: `build` has the compiler, the -dev packages and fastddsgen (with its Java runtime);
# the runtime stage has only the shared libraries the binaries load (checked with ldd) and the
# binaries. Steps are ordered for the layer cache: the package layers come before any source
# is copied, so a change to the sources rebuilds only the compile step and the final COPY.
# BASE must be Debian bookworm (or derived from it): the package names below are bookworm's.
# No stage runs npm or needs node: the dashboard's libraries (from npm, pinned by
# web/package-lock.json, embedded into wingman-monitor) come from the host build as the build
# context `web-vendor`; web/CMakeLists.txt checks that they are all there and come from the same
# package-lock.json. Without --build-context web-vendor=..., the stage of that name below stops
# the build saying so.
ARG BASE=debian:bookworm-slim

FROM ${BASE} AS web-vendor
RUN echo "docker/Dockerfile: the dashboard's front-end files are missing: build on the host first" \
         "(./build.sh build runs npm ci and fills build/web/vendor), then pass" \
         "--build-context web-vendor=build/web/vendor to podman build / docker buildx build" >&2 \
 && exit 1

FROM ${BASE} AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      g++ cmake ninja-build pkg-config fastddsgen libfastrtps-dev libfastcdr-dev \
      libboost-graph-dev libcli11-dev libeigen3-dev libslicot-dev liblapack-dev \
      libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Only what the targets need (no tests/, bench/, scenarios/).
COPY CMakeLists.txt ./
COPY util util
COPY core core
COPY topology topology
COPY scenario scenario
COPY reference reference
COPY sim sim
COPY idl idl
COPY protocol protocol
COPY security security
COPY transport transport
COPY runtime runtime
COPY web web
COPY agents agents
COPY monitor monitor
COPY launcher launcher
COPY cli cli
COPY --from=web-vendor / web-vendor/
ARG JOBS=2
ARG TARGETS="wingman-agent wingman-monitor"
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DWINGMAN_TESTS=OFF -DWINGMAN_BENCH=OFF \
      -DWINGMAN_WEB_VENDOR_DIR=/src/web-vendor \
 && cmake --build build -j "${JOBS}" --target ${TARGETS} \
 && strip build/bin/*

# fast-discovery-server (Debian fastdds-tools), the Discovery Server `wingman kube` runs: only its
# binary, which needs only libfastrtps2.9 (the package's `fastdds` wrapper would bring python3). A
# stage of its own, so that neither a source change nor the build stage's packages rerun it.
FROM ${BASE} AS discovery-server
RUN apt-get update \
 && cd /tmp && apt-get download fastdds-tools \
 && dpkg-deb -x fastdds-tools_*.deb /tmp/fastdds-tools \
 && install -m 0755 /tmp/fastdds-tools/usr/bin/fast-discovery-server /usr/local/bin/ \
 && rm -rf /tmp/fastdds-tools* /var/lib/apt/lists/*

FROM ${BASE}
# The runtime libraries of the binaries (their own dependencies come with them). The CLI needs
# no others (graphviz and gnuplot, for drawings and plots, are left out).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libfastrtps2.9 libboost-graph1.74.0 libyaml-cpp0.7 libspdlog1.10 libslicot0 \
      liblapack3 libgfortran5 \
 && apt-get clean && rm -rf /var/lib/apt/lists/*
COPY --from=discovery-server /usr/local/bin/fast-discovery-server /usr/local/bin/
COPY --from=build /src/build/bin/ /usr/local/bin/
WORKDIR /wingman
LABEL org.opencontainers.image.title="wingman" \
      org.opencontainers.image.description="wingman-agent and wingman-monitor: one UAV per container over Fast DDS"
CMD ["wingman-agent", "--help"]
