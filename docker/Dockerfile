# Sinew: the master (sinew), the worker (sinew-worker) and the evaluator
# (sinew-eval) in one image.
#
#   scripts/docker-base-image.sh                      # sinew-base:bookworm, offline
#   docker build --network host -f docker/Dockerfile -t sinew:latest .
#
# FROM a locally built Debian bookworm (debootstrap + docker import; no image
# registry needed). The only thing either stage downloads is Debian packages.

ARG BASE_IMAGE=sinew-base:bookworm

# --- build: compile the release configuration, without tests or benchmarks --
FROM ${BASE_IMAGE} AS build

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      cmake ninja-build g++ pkg-config \
      libode-dev libeigen3-dev libzmq3-dev cppzmq-dev libsodium-dev \
      libprotobuf-dev protobuf-compiler libspdlog-dev libfmt-dev \
      libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libcpp-httplib-dev libboost-dev \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
# Only what the build reads (.dockerignore keeps the context to these too),
# so edits to tests, docs or scripts do not invalidate the compile layer.
COPY CMakeLists.txt CMakePresets.json ./
COPY proto/ proto/
COPY common/ common/
COPY tasks/ tasks/
COPY master/ master/
COPY worker/ worker/

# The same flags as the `release` preset (RelWithDebInfo: optimised, with
# debug info for backtraces), minus tests, benchmarks, the Python package
# (python/) and `sinew report` (its browser libraries come from npm: make
# reports outside the image). Warnings stay warnings here; CI's preset build
# is where they are errors.
ARG JOBS=2
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DSINEW_BUILD_TESTS=OFF -DSINEW_BUILD_BENCH=OFF -DSINEW_REPORT=OFF -DSINEW_PYTHON=OFF \
 && nice -n 19 cmake --build build --parallel "${JOBS}" \
 && mkdir -p /out \
 && cp build/master/sinew build/worker/sinew-worker build/worker/sinew-eval /out/

# --- runtime: the shared libraries the three binaries load, nothing else -----
FROM ${BASE_IMAGE} AS runtime

# From `ldd` on the binaries: ODE, ZeroMQ, protobuf, spdlog + fmt, yaml-cpp,
# cpp-httplib (the dashboard).
# apt brings their own dependencies (libccd2, libsodium23, libpgm, libnorm, ...).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libode8 libzmq5 libprotobuf32 libspdlog1.10 libfmt9 libyaml-cpp0.7 libcpp-httplib0.11 \
 && rm -rf /var/lib/apt/lists/*

COPY --from=build /out/ /usr/local/bin/
COPY configs/ /opt/sinew/configs/

# Fail the build, not the first run, if a library is missing or a shipped
# config no longer parses.
RUN set -e; \
    for b in sinew sinew-worker sinew-eval; do \
      if ldd "/usr/local/bin/$b" | grep 'not found'; then echo "missing libraries for $b" >&2; exit 1; fi; \
    done; \
    sinew --version; \
    sinew config /opt/sinew/configs/quickstart.yaml >/dev/null

# Not root by default. The master writes its run directory under the working
# directory (runs/NAME-TIMESTAMP) unless given --out; compose mounts the host's
# runs/ there and runs the master as the host user so the files are theirs.
RUN useradd --uid 10001 --user-group --home-dir /sinew --create-home sinew \
 && mkdir -p /sinew/runs && chown sinew:sinew /sinew/runs
USER sinew
WORKDIR /sinew

CMD ["sinew", "--help"]
