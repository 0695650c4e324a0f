"""Operations: readiness, metrics, and the committed OpenAPI document."""

from __future__ import annotations

from pathlib import Path

import yaml
from fastapi.testclient import TestClient
from prometheus_client.parser import text_string_to_metric_families

from service.app import create_app
from service.cli import render_openapi
from service.db.engine import build_engine
from service.db.migrate import downgrade
from service.settings import Settings
from tests.conftest import ADMIN, Api, experience

ROOT = Path(__file__).resolve().parents[2]


def test_readyz_reports_the_migration_head(api: Api, app_settings: Settings) -> None:
    ready = api.as_key(None).get("/readyz")
    assert ready.status_code == 200
    assert ready.json()["status"] == "ready"
    engine = build_engine(app_settings)
    downgrade(engine, "base")
    engine.dispose()
    stale = api.as_key(None).get("/readyz")
    assert stale.status_code == 503
    assert "physmem migrate" in stale.json()["detail"]


def test_metrics_count_requests_experiences_and_rules(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json={"experiences": [experience(i) for i in range(3)]})
    api.post("/v1/spaces/lab/principles", json={"type": "AVOID", "statement": "Avoid."})
    text = api.get("/metrics").text
    assert "# TYPE physmem_http_requests_total counter" in text
    assert (
        'physmem_http_requests_total{method="POST",route="/v1/spaces/{space}/experiences",'
        'status="201"} 1' in text
    )
    assert 'physmem_experiences_recorded_total{space="lab"} 3' in text
    assert 'physmem_experiences{space="lab"} 3' in text
    assert 'physmem_rules{space="lab",status="active",tier="principle"} 1' in text
    assert "physmem_http_request_duration_seconds_bucket" in text


def test_metrics_parse_as_prometheus_text_with_exact_values(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json={"experiences": [experience(i) for i in range(3)]})
    families = {f.name: f for f in text_string_to_metric_families(api.get("/metrics").text)}
    [recorded] = families["physmem_experiences_recorded"].samples
    assert (recorded.name, recorded.labels, recorded.value) == (
        "physmem_experiences_recorded_total",
        {"space": "lab"},
        3,
    )
    assert [s.value for s in families["physmem_spaces"].samples] == [1]
    latency = families["physmem_http_request_duration_seconds"]
    assert latency.type == "histogram"
    assert {s.labels["le"] for s in latency.samples if "le" in s.labels} >= {"0.001", "+Inf"}
    assert not any(name.endswith("_created") for name in families)


def test_committed_openapi_matches_the_app(app_settings: Settings) -> None:
    committed = (ROOT / "openapi.yaml").read_text()
    generated = render_openapi(create_app(app_settings).openapi())
    assert yaml.safe_load(committed) == yaml.safe_load(generated), (
        "openapi.yaml is stale: run `physmem openapi > openapi.yaml`"
    )


def test_every_operation_has_an_id_and_declares_its_errors(app_settings: Settings) -> None:
    spec = create_app(app_settings).openapi()
    for path, methods in spec["paths"].items():
        for method, operation in methods.items():
            assert operation.get("operationId"), (method, path)
            if path.startswith("/v1/"):
                assert {"401", "422"} <= set(operation["responses"]), (method, path)


def test_unknown_path_is_a_json_404(app_settings: Settings) -> None:
    with TestClient(create_app(app_settings)) as client:
        response = client.get("/v2/nothing", headers={"Authorization": f"Bearer {ADMIN}"})
        assert response.status_code == 404
        assert response.json() == {"detail": "Not Found"}
