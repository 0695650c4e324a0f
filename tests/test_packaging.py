"""Files that no test runs directly: the compose file, the Dockerfile, the CI entry point."""

from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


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


def test_dockerfile_copies_what_the_package_needs() -> None:
    lines = (ROOT / "Dockerfile").read_text().splitlines()
    copied = {part for line in lines if line.startswith("COPY") for part in line.split()[1:-1]}
    assert {"clients", "service", "migrations", "pyproject.toml", "README.md"} <= copied
    assert any("physmem" in line and line.startswith("CMD") for line in lines)


def test_ci_runs_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "bash scripts/test.sh" in readme
    assert "bash scripts/test.sh" in ci
