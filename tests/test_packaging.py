"""Files that no test runs directly: the compose file, the Dockerfile, the CI entry point."""

from __future__ import annotations

import fnmatch
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import yaml
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
# Offline: the installed setuptools (the dev extra pins one that reads pyproject.toml).
_PIP_WHEEL = (sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q")


def _copied(dockerfile: str) -> list[str]:
    """The build-context paths the Dockerfile's COPY lines take (flags such as --chown aside)."""
    sources: list[str] = []
    for line in dockerfile.splitlines():
        if line.startswith("COPY"):
            sources += [part for part in line.split()[1:-1] if not part.startswith("--")]
    return sources


def _context(into: Path) -> Path:
    """A build context holding only what the Dockerfile copies, less what .dockerignore drops."""
    ignored = [
        line.strip().removeprefix("**/")
        for line in (ROOT / ".dockerignore").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    into.mkdir(parents=True)
    for source in _copied((ROOT / "Dockerfile").read_text()):
        path = ROOT / source
        if path.is_dir():
            shutil.copytree(
                path, into / source, symlinks=True, ignore=shutil.ignore_patterns(*ignored)
            )
        else:
            shutil.copy2(path, into / source)
    return into


def _wheel(source: Path, out: Path) -> zipfile.ZipFile:
    built = subprocess.run(
        [*_PIP_WHEEL, "--wheel-dir", str(out), str(source)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert built.returncode == 0, built.stderr
    [wheel] = out.glob("*.whl")
    return zipfile.ZipFile(wheel)


def test_compose_runs_the_service_on_postgres_with_health_checks() -> None:
    compose = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    services = compose["services"]
    assert set(services) == {"postgres", "physmem"}
    for service in services.values():
        assert service["healthcheck"]["test"], service
    app = services["physmem"]
    assert app["depends_on"]["postgres"]["condition"] == "service_healthy"
    assert app["environment"]["PHYSMEM_DATABASE_URL"].startswith("postgresql+psycopg://")
    assert "readyz" in " ".join(app["healthcheck"]["test"])


def test_compose_takes_secrets_from_the_environment_and_names_its_volumes() -> None:
    text = (ROOT / "docker-compose.yml").read_text()
    compose = yaml.safe_load(text)
    postgres, app = compose["services"]["postgres"], compose["services"]["physmem"]
    assert postgres["environment"]["POSTGRES_PASSWORD"].startswith("${POSTGRES_PASSWORD:?")
    assert "${POSTGRES_PASSWORD}@" in app["environment"]["PHYSMEM_DATABASE_URL"]
    assert app["environment"]["PHYSMEM_ADMIN_KEY"].startswith("${PHYSMEM_ADMIN_KEY:?")
    [published] = app["ports"]
    assert not published.startswith("127.0.0.1")
    assert published.startswith("${")  # address and host ports come from the environment
    for service in (postgres, app):
        for volume in service["volumes"]:
            assert volume.split(":")[0] in compose["volumes"], volume
    assert any(v.endswith(":/data") for v in app["volumes"])


def test_dockerfile_copies_what_the_package_needs() -> None:
    lines = (ROOT / "Dockerfile").read_text().splitlines()
    copied = set(_copied("\n".join(lines)))
    assert {"clients", "service", "migrations", "pyproject.toml", "README.md"} <= copied
    assert any("physmem" in line and line.startswith("CMD") for line in lines)


def test_the_wheels_build_from_exactly_what_the_dockerfile_copies(tmp_path: Path) -> None:
    context = _context(tmp_path / "context")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    names = set(_wheel(context, tmp_path / "service-wheel").namelist())
    for package in project["packages"]:
        folder = package.replace(".", "/") + "/"
        assert any(n.startswith(folder) and n.endswith(".py") for n in names), package
    shipped = [
        (package, pattern) for package, p in project["package-data"].items() for pattern in p
    ]
    for package, pattern in shipped:
        folder = ROOT / project["package-dir"].get(package, package.replace(".", "/"))
        if any(folder.glob(pattern)):  # a pattern nothing in the tree matches ships nothing
            wanted = package.replace(".", "/") + "/" + pattern
            assert fnmatch.filter(names, wanted), wanted
    client = set(_wheel(context / "clients", tmp_path / "client-wheel").namelist())
    assert {"physmem_client/__init__.py", "physmem_client/py.typed"} <= client


def test_the_image_runs_as_a_user_and_binds_where_told() -> None:
    lines = (ROOT / "Dockerfile").read_text().splitlines()
    users = [line.split()[1] for line in lines if line.startswith("USER")]
    assert users
    assert users[-1] not in ("root", "0")
    assert "PHYSMEM_HOST=0.0.0.0" in "\n".join(lines)
    assert not any(line.startswith("VOLUME") for line in lines)  # compose names its volumes


def _image_requirements() -> list[Requirement]:
    """What the image installs from the index: the service's dependencies and postgres extra,
    the client's dependencies, and the build backend for the two local packages."""
    service = tomllib.loads((ROOT / "pyproject.toml").read_text())
    client = tomllib.loads((ROOT / "clients" / "pyproject.toml").read_text())["project"]
    declared = [
        *service["project"]["dependencies"],
        *service["project"]["optional-dependencies"]["postgres"],
        *client["dependencies"],
        *service["build-system"]["requires"],
    ]
    local = {canonicalize_name(service["project"]["name"]), canonicalize_name(client["name"])}
    return [r for r in map(Requirement, declared) if canonicalize_name(r.name) not in local]


def _locked() -> dict[str, tuple[str, list[str]]]:
    """requirements.lock as {name: (version, hashes)}."""
    text = (ROOT / "requirements.lock").read_text().replace("\\\n", " ")
    pins: dict[str, tuple[str, list[str]]] = {}
    for line in text.splitlines():
        if line and not line.startswith((" ", "#")):
            pin, *options = line.split()
            name, version = pin.split("==")
            hashes = [o.removeprefix("--hash=") for o in options if o.startswith("--hash=")]
            pins[canonicalize_name(name)] = (version, hashes)
    return pins


def test_the_lock_pins_every_dependency_the_image_declares_within_its_bounds() -> None:
    locked = _locked()
    assert locked
    for name, (_, hashes) in locked.items():
        assert hashes, name
        assert all(h.startswith("sha256:") for h in hashes), name
    for requirement in _image_requirements():
        name = canonicalize_name(requirement.name)
        assert name in locked, (
            f"{name} is declared but not in requirements.lock: bash scripts/lock.sh"
        )
        assert requirement.specifier.contains(locked[name][0], prereleases=True), (
            f"requirements.lock has {name}=={locked[name][0]}, pyproject asks {requirement}"
        )
    assert "physmem-client" not in locked  # the repository's own clients/, never the index's


def test_the_image_installs_the_lock_with_hashes_and_nothing_else_from_the_index() -> None:
    dockerfile = (ROOT / "Dockerfile").read_text()
    installs = [line for line in dockerfile.splitlines() if "pip install" in line]
    assert any("--require-hashes -r requirements.lock" in line for line in installs)
    assert "requirements.lock" in _copied(dockerfile)
    others = [line for line in installs if "requirements.lock" not in line]
    assert others
    assert all("--no-deps" in line for line in others), others


def test_ci_runs_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "bash scripts/test.sh" in readme
    assert "bash scripts/test.sh" in ci
