#!/usr/bin/env bash
# Set up ./.venv with every extra and run lint, types and the tests on SQLite and PostgreSQL.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/venv.sh
physmem_venv "all"

export HF_HUB_OFFLINE=1
export PHYSMEM_TEST_POSTGRES_URL="${PHYSMEM_TEST_POSTGRES_URL:-postgresql+psycopg://postgres@127.0.0.1:5432/test}"

postgres_up() {
  .venv/bin/python - <<'PY'
import os, sys
import psycopg
url = os.environ["PHYSMEM_TEST_POSTGRES_URL"].replace("postgresql+psycopg://", "postgresql://")
try:
    psycopg.connect(url, connect_timeout=3).close()
except Exception:
    sys.exit(1)
PY
}

if postgres_up; then
  export PHYSMEM_REQUIRE_POSTGRES=1
elif command -v pg_ctlcluster >/dev/null 2>&1 && [ -d /etc/postgresql ]; then
  echo "physmem: PostgreSQL is down; starting it" >&2
  for version in $(ls /etc/postgresql); do
    pg_ctlcluster --skip-systemctl-redirect "$version" main start || true
  done
  for _ in $(seq 1 30); do postgres_up && break; sleep 1; done
  postgres_up || { echo "physmem: PostgreSQL is installed but would not start" >&2; exit 1; }
  export PHYSMEM_REQUIRE_POSTGRES=1
else
  echo "################################################################" >&2
  echo "# physmem: NO PostgreSQL INSTALLED: the PostgreSQL tests SKIP  #" >&2
  echo "################################################################" >&2
fi

# The console's browser tests drive the system's Chromium (never a downloaded one); they skip
# without it, so a failed install is loud but not fatal.
if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "physmem: installing Chromium for the console tests (apt-get install -y chromium)" >&2
  if ! { apt-get install -y chromium >/dev/null 2>&1 \
      || { apt-get update >/dev/null 2>&1 && apt-get install -y chromium >/dev/null 2>&1; }; }; then
    echo "################################################################" >&2
    echo "# physmem: COULD NOT INSTALL CHROMIUM: the console tests SKIP  #" >&2
    echo "################################################################" >&2
  fi
elif [ ! -x /usr/bin/chromium ]; then
  echo "################################################################" >&2
  echo "# physmem: NO CHROMIUM (/usr/bin/chromium): console tests SKIP #" >&2
  echo "################################################################" >&2
fi

.venv/bin/ruff check service clients migrations tests bench sim_harness
.venv/bin/mypy
# pytest exits 5 when it collects nothing; set -e turns that into a failure too. The suite is
# spread over the cores (PHYSMEM_TEST_WORKERS, default: as many as there are), a file's tests
# on one worker so module fixtures (servers, the browser) start once.
.venv/bin/pytest -n "${PHYSMEM_TEST_WORKERS:-auto}" --dist loadfile "$@"
