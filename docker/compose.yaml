# A master running one experiment and N workers, all on this machine.
#
#   scripts/docker-up.sh 4                # builds what is missing, then runs this
#   docker-compose -f docker/compose.yaml up --scale worker=4 --exit-code-from master
#
# `--exit-code-from master` (which implies --abort-on-container-exit) stops the
# workers when the master's run ends and returns the master's exit code. The
# run directory lands in the host's runs/ (runs/NAME-TIMESTAMP, as with a
# native `sinew run`).
#
# Host networking for both services: the master binds loopback, which the
# containers share with the host, and nothing relies on a docker bridge
# (this project's machines run dockerd with --iptables=false).
#
# Settings (environment variables, all optional):
#   SINEW_IMAGE      image to run                     (sinew:latest)
#   SINEW_CONFIG     experiment config in the image   (/opt/sinew/configs/quickstart.yaml)
#   SINEW_ARGS       more `sinew run` arguments, e.g. "--generations 3 --set ga.population=20"
#                    or "--out runs/mine" (relative to the runs/ mount's parent)
#   SINEW_BIND       address the master binds         (127.0.0.1; 0.0.0.0 for remote workers,
#                    which needs CURVE keys or --insecure in SINEW_ARGS)
#   SINEW_PORT       its port                         (5555)
#   SINEW_MASTER     where workers connect            (127.0.0.1:5555)
#   SINEW_RUNS_DIR   host folder for run directories  (../runs, i.e. the repository's runs/)
#   SINEW_UID, SINEW_GID  who the master runs as, so the files are yours
#                    (scripts/docker-up.sh sets them to your ids; default 0, root)

x-sinew-image: &image
  image: ${SINEW_IMAGE:-sinew:latest}
  network_mode: host
  init: true

services:
  master:
    <<: *image
    build:
      context: ..
      dockerfile: docker/Dockerfile
      network: host
    user: "${SINEW_UID:-0}:${SINEW_GID:-0}"
    working_dir: /sinew
    volumes:
      - ${SINEW_RUNS_DIR:-../runs}:/sinew/runs
    command: >-
      sinew run ${SINEW_CONFIG:-/opt/sinew/configs/quickstart.yaml}
      --workers 0 --bind tcp://${SINEW_BIND:-127.0.0.1}:${SINEW_PORT:-5555}
      ${SINEW_ARGS:-}

  worker:
    <<: *image
    depends_on:
      - master
    # With host networking every replica has the host's name and, inside its
    # container, pid 1, so the default id (HOST:PID) would be the same for all:
    # give each a random suffix for the master's log. `--processes 1` puts the
    # evaluation process under a supervisor that starts it again after a crash
    # or a hang: a container that exited would stop every container
    # (--abort-on-container-exit), run and all.
    command:
      - sh
      - -c
      - >-
        exec sinew-worker --connect tcp://${SINEW_MASTER:-127.0.0.1:5555} --processes 1
        --id "$$(hostname)-docker-$$(od -An -N3 -tx1 /dev/urandom | tr -d ' ')"
