#!/usr/bin/env bash
#SBATCH --job-name=brickcast-agent
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# One brickcast agent per array task, connecting back to a manager. `brickcast render
# --agents slurm:N` submits this with the variables below set; to submit agents yourself:
#   BRICKCAST_MANAGER=tcp://manager-host:5555 sbatch --array=0-15 tools/slurm/brickcast-agent.sbatch
# (a non-loopback manager needs CURVE: add --key/--server-key through BRICKCAST_AGENT_ARGS).
set -euo pipefail
: "${BRICKCAST_MANAGER:?set BRICKCAST_MANAGER to the endpoint of the manager, e.g. tcp://host:5555}"
bin=${BRICKCAST_BIN:-brickcast}
# shellcheck disable=SC2086 # BRICKCAST_AGENT_ARGS is a list of words
exec "$bin" agent --connect "$BRICKCAST_MANAGER" --device "${BRICKCAST_DEVICE:-cpu}" --give-up 60 ${BRICKCAST_AGENT_ARGS:-}
