"""Security: every operation denies by default, rate limits, CORS, logs without secrets."""

from __future__ import annotations

import itertools
import re
import time
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.settings import Settings
from tests.conftest import ADMIN, Api, experience
from tests.e2e.server import Server
from tests.images import keyframe_name, png_base64

ROOT = Path(__file__).resolve().parents[2]
ALL = {"robot", "planner", "operator", "admin"}
RULE = {
    "type": "AVOID",
    "statement": "Do not insert while blocked.",
    "actions": ["insert"],
    "when": {"key": "blocked", "op": "eq", "value": True},
}

# operationId -> (body, roles allowed). A new operation fails the coverage test until it is
# placed here, so nothing is reachable by accident.
MATRIX: dict[str, tuple[Any, set[str]]] = {
    "healthz": (None, ALL),
    "readyz": (None, ALL),
    "metrics": (None, {"operator", "admin"}),
    "createSpace": ({"name": "lab", "task": {"name": "lab"}}, {"admin"}),
    "listSpaces": (None, ALL),
    "getSpace": (None, ALL),
    "updateSpace": ({"config": {"n_max": 100}}, {"operator", "admin"}),
    "deleteSpace": (None, {"admin"}),
    "recordExperiences": (experience(), {"robot", "operator", "admin"}),
    "listExperiences": (None, {"planner", "operator", "admin"}),
    "getKeyframe": (None, {"planner", "operator", "admin"}),
    "endEpisode": ({"success": True}, {"robot", "operator", "admin"}),
    "getContext": (None, ALL),
    "consolidateSpace": (None, {"operator", "admin"}),
    "getStats": (None, {"planner", "operator", "admin"}),
    "exportRules": (None, {"operator", "admin"}),
    "importRules": ({"principles": []}, {"operator", "admin"}),
    "listHypotheses": (None, {"planner", "operator", "admin"}),
    "createHypothesis": ({**RULE, "actions": ["pick"]}, {"operator", "admin"}),
    "getHypothesis": (None, {"planner", "operator", "admin"}),
    "updateHypothesis": ({"confidence": 0.6}, {"operator", "admin"}),
    "deleteHypothesis": (None, {"operator", "admin"}),
    "getHypothesisHistory": (None, {"planner", "operator", "admin"}),
    "listPrinciples": (None, {"planner", "operator", "admin"}),
    "createPrinciple": (RULE, {"operator", "admin"}),
    "getPrinciple": (None, {"planner", "operator", "admin"}),
    "updatePrinciple": ({"confidence": 0.6}, {"operator", "admin"}),
    "deletePrinciple": (None, {"operator", "admin"}),
    "getPrincipleHistory": (None, {"planner", "operator", "admin"}),
    "createKey": ({"role": "robot", "spaces": ["lab"]}, {"admin"}),
    "listKeys": (None, {"admin"}),
    "revokeKey": (None, {"admin"}),
}


def _operations(app_settings: Settings) -> list[tuple[str, str, str]]:
    spec = create_app(app_settings).openapi()
    return [
        (op["operationId"], method.upper(), path)
        for path, methods in spec["paths"].items()
        for method, op in methods.items()
    ]


def test_the_matrix_covers_every_operation(app_settings: Settings) -> None:
    assert {op for op, _, _ in _operations(app_settings)} == set(MATRIX)


_serial = itertools.count()


def _fresh(api: Api) -> dict[str, str]:
    """A space with one rule of each tier and a spare key, for one request."""
    if api.get("/v1/spaces/lab").status_code == 404:
        api.space()
    n = next(_serial)
    hypothesis = api.post(
        "/v1/spaces/lab/hypotheses", json={**RULE, "statement": f"h{n}", "actions": [f"lift{n}"]}
    )
    principle = api.post(
        "/v1/spaces/lab/principles", json={**RULE, "statement": f"p{n}", "actions": [f"drop{n}"]}
    )
    spare = api.post("/v1/keys", json={"role": "robot", "spaces": ["lab"]}).json()["id"]
    framed = experience(
        1000 + n, observation={"keyframes": [{"role": "before", "data": png_base64(n)}]}
    )
    assert api.post("/v1/spaces/lab/experiences", json=framed).status_code == 201
    return {
        "name": keyframe_name(png_base64(n)),
        "space": "lab",
        "rule_id": "",
        "key_id": spare,
        "episode": "1",
        "hypothesis": hypothesis.json()["id"],
        "principle": principle.json()["id"],
    }


@pytest.mark.parametrize("role", sorted(ALL))
def test_every_operation_by_role(api: Api, app_settings: Settings, role: str) -> None:
    for operation, method, path in _operations(app_settings):
        body, allowed = MATRIX[operation]
        values = _fresh(api)
        values["rule_id"] = values["hypothesis" if "Hypothes" in operation else "principle"]
        url = path.format(**values)
        key = api.as_key(api.new_key(role, ["lab"]))
        if operation == "createSpace":
            api.delete("/v1/spaces/lab")
        response = key.request(method, url, json=body)
        if role in allowed:
            assert response.status_code < 400, (role, operation, response.text)
        else:
            assert response.status_code == 403, (role, operation, response.status_code)


def test_rate_limit_answers_429_with_retry_after(migrated: Settings) -> None:
    settings = migrated.model_copy(update={"rate_limit_per_second": 1.0, "rate_limit_burst": 3})
    with TestClient(create_app(settings)) as client:
        headers = {"Authorization": f"Bearer {ADMIN}"}
        answers = [client.get("/v1/spaces", headers=headers) for _ in range(4)]
        assert [a.status_code for a in answers] == [200, 200, 200, 429]
        assert int(answers[-1].headers["retry-after"]) >= 1
        assert "request rate" in answers[-1].json()["detail"]
        other = client.post("/v1/keys", headers=headers, json={"role": "planner"})
        assert other.status_code == 429  # the admin key is still over
        assert client.get("/healthz").status_code == 200  # no key, no bucket


def test_cors_is_off_unless_configured(migrated: Settings) -> None:
    preflight = {"Origin": "https://ops.example", "Access-Control-Request-Method": "GET"}
    with TestClient(create_app(migrated)) as client:
        response = client.options("/v1/spaces", headers=preflight)
        assert "access-control-allow-origin" not in response.headers
    configured = migrated.model_copy(update={"cors_origins": ["https://ops.example"]})
    with TestClient(create_app(configured)) as client:
        response = client.options("/v1/spaces", headers=preflight)
        assert response.headers["access-control-allow-origin"] == "https://ops.example"


def test_no_sql_is_built_from_strings() -> None:
    pattern = re.compile(r"(text|execute|exec_driver_sql)\(\s*(f[\"']|[\"'][^\"']*[\"']\s*[%+])")
    offenders = [
        f"{path.relative_to(ROOT)}:{n}"
        for path in (ROOT / "service").rglob("*.py")
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if pattern.search(line) or (".format(" in line and "SELECT" in line.upper())
    ]
    assert offenders == []


@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_secrets_never_reach_the_log(database_url: str, tmp_path: Path) -> None:
    server = Server(database_url, tmp_path, ADMIN, {"PHYSMEM_LOG_LEVEL": "DEBUG"}).start()
    try:
        headers = {"Authorization": f"Bearer {ADMIN}"}
        httpx.post(
            server.url + "/v1/spaces",
            headers=headers,
            json={"name": "lab", "task": {"name": "lab"}},
        ).raise_for_status()
        made = httpx.post(server.url + "/v1/keys", headers=headers, json={"role": "robot"})
        secret = made.json()["key"]
        httpx.get(server.url + "/v1/spaces", headers={"Authorization": f"Bearer {secret}"})
        httpx.get(server.url + "/v1/spaces", headers={"Authorization": "Bearer pm_wrong_guess"})
        listed = httpx.get(server.url + "/v1/keys", headers=headers).text
    finally:
        server.stop()
    log = server.log_path.read_text()
    for value in (ADMIN, secret, "pm_wrong_guess"):
        assert value not in log
    assert secret not in listed


def test_failed_authentications_are_limited_per_address_before_the_lookup(
    migrated: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    from service.operations.keys import Authenticator

    looked_up: list[str] = []
    real = Authenticator._lookup

    def counting(self: Authenticator, wanted: str) -> Any:
        looked_up.append(wanted)
        return real(self, wanted)

    monkeypatch.setattr(Authenticator, "_lookup", counting)
    settings = migrated.model_copy(
        update={"auth_failures_per_second": 0.01, "auth_failure_burst": 5}
    )
    with TestClient(create_app(settings)) as client:
        answers = [
            client.get("/v1/spaces", headers={"Authorization": f"Bearer pm_guess_{n}"})
            for n in range(12)
        ]
        assert [a.status_code for a in answers] == [401] * 5 + [429] * 7
        assert len(looked_up) == 5  # the guesses past the allowance cost no lookup
        assert int(answers[-1].headers["retry-after"]) >= 1
        assert "failed authentications" in answers[-1].json()["detail"]
        # Another address is not held back by this one's guesses.
        other = TestClient(client.app, client=("10.0.0.9", 5000))
        assert other.get(
            "/v1/spaces", headers={"Authorization": f"Bearer {ADMIN}"}
        ).status_code == (200)


@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_failed_authentications_are_limited_on_a_real_server(
    database_url: str, tmp_path: Path
) -> None:
    env = {"PHYSMEM_AUTH_FAILURES_PER_SECOND": "1", "PHYSMEM_AUTH_FAILURE_BURST": "3"}
    server = Server(database_url, tmp_path, ADMIN, env).start()
    try:
        with httpx.Client(base_url=server.url, timeout=10) as client:
            codes = [
                client.get("/v1/spaces", headers={"Authorization": f"Bearer pm_guess_{n}"})
                for n in range(6)
            ]
            assert [c.status_code for c in codes[:3]] == [401, 401, 401]
            limited = codes[-1]
            assert limited.status_code == 429
            assert int(limited.headers["retry-after"]) >= 1
            time.sleep(float(limited.headers["retry-after"]))
            again = client.get("/v1/spaces", headers={"Authorization": "Bearer pm_guess_late"})
            assert again.status_code == 401  # the allowance refills
    finally:
        server.stop()


def test_metrics_show_a_scoped_key_only_its_spaces(api: Api) -> None:
    for name in ("lab", "secret-project"):
        api.space(name)
        assert api.post(f"/v1/spaces/{name}/experiences", json=experience()).status_code == 201
    everything = api.get("/metrics").text
    assert 'space="secret-project"' in everything
    assert "physmem_spaces 2" in everything
    scoped = api.as_key(api.new_key("operator", ["lab"])).get("/metrics")
    assert scoped.status_code == 200
    assert "secret-project" not in scoped.text
    assert 'physmem_experiences{space="lab"} 1' in scoped.text
    assert 'physmem_experiences_recorded_total{space="lab"} 1' in scoped.text
    assert "physmem_spaces 1" in scoped.text
    # Process-wide series add up every space, so a scoped key does not get them.
    assert "physmem_http_requests_total{" not in scoped.text
