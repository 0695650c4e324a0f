#!/usr/bin/env bash
# Set up ./.venv (pip runs only when the packaging files changed) and serve PhysMem on the
# embedded SQLite default (./var/physmem.db).
# Extra arguments go to `physmem serve`, e.g. --port 8080.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/venv.sh
physmem_venv_if_changed "postgres,demo"
exec .venv/bin/physmem serve "$@"
