#!/usr/bin/env bash
# Write requirements.lock: every third-party package the Docker image installs, pinned with
# hashes, from pyproject.toml's dependencies and its postgres extra, the client's dependencies
# and the build backend (setuptools) the image builds the two local packages with.
# physmem-client is this repository's clients/ folder, not a PyPI package, so it is left out and
# its own dependencies go in. Run it with the Python of the image (3.11) after changing either
# pyproject.toml: bash scripts/lock.sh
set -euo pipefail
cd "$(dirname "$0")/.."
python="${PYTHON:-python3.11}"
tools="$(mktemp -d)"
trap 'rm -rf "$tools"' EXIT
"$python" -m venv "$tools/venv"
"$tools/venv/bin/pip" install --quiet "pip-tools==7.5.2"
"$tools/venv/bin/python" - <<'PY' |
import re
import tomllib

service = tomllib.load(open("pyproject.toml", "rb"))
client = tomllib.load(open("clients/pyproject.toml", "rb"))
wanted = [
    *service["project"]["dependencies"],
    *service["project"]["optional-dependencies"]["postgres"],
    *client["project"]["dependencies"],
    *service["build-system"]["requires"],
]
for requirement in wanted:
    if re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0] != "physmem-client":
        print(requirement)
PY
CUSTOM_COMPILE_COMMAND="bash scripts/lock.sh" "$tools/venv/bin/pip-compile" \
    --quiet --generate-hashes --allow-unsafe --strip-extras --no-emit-index-url \
    --no-emit-find-links --output-file requirements.lock -
# pip-compile read the list from its standard input ("-r -"); say where the list came from.
sed -i 's/\(#.*\)-r -$/\1pyproject.toml/' requirements.lock
