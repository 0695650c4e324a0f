# Sourced by serve.sh and test.sh: make ./.venv and install the project into it.
# usage: physmem_venv "<extras>"   e.g. physmem_venv "postgres" or physmem_venv "all"
physmem_venv() {
  local extras="$1"
  local python="${PYTHON:-}"
  if [ -z "$python" ]; then
    for candidate in python3.11 python3 python; do
      if command -v "$candidate" >/dev/null 2>&1 &&
         "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        python="$candidate"; break
      fi
    done
  fi
  [ -n "$python" ] || { echo "physmem: Python 3.11 or newer is needed" >&2; return 1; }
  [ -x .venv/bin/python ] || "$python" -m venv .venv
  .venv/bin/python -m pip install --quiet --upgrade pip
  case "$extras" in
    *all*|*semantic*)
      # The CPU build of torch first: sentence-transformers would otherwise pull a CUDA build.
      .venv/bin/python -m pip install --quiet "torch==2.13.0" ;;
  esac
  .venv/bin/python -m pip install --quiet -e ./clients -e ".[$extras]"
}
