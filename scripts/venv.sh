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

# The same, skipped when nothing that decides what gets installed (the two pyproject.toml
# files, this script, the extras) changed since the last install into this .venv: the code
# itself is installed editable. serve.sh uses it, so a restart does not wait for pip.
# Remove .venv/.physmem-installed to install again anyway.
physmem_venv_if_changed() {
  local extras="$1"
  local stamp=".venv/.physmem-installed"
  local wanted
  wanted="$(cat pyproject.toml clients/pyproject.toml scripts/venv.sh | physmem_digest) [$extras]"
  if [ -x .venv/bin/python ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$wanted" ]; then
    return 0
  fi
  rm -f "$stamp"
  physmem_venv "$extras"
  echo "$wanted" > "$stamp"
}

physmem_digest() {
  if command -v sha256sum >/dev/null 2>&1; then
    sha256sum | cut -d' ' -f1
  else
    shasum -a 256 | cut -d' ' -f1
  fi
}
