"""Log lines: one a request, one a consolidation cycle; text or JSON; never a secret."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import httpx
import pytest

from service.logs import JsonFormatter, TextFormatter, event
from tests.conftest import ADMIN, Api, experience
from tests.e2e.server import Server


def _events(caplog: pytest.LogCaptureFixture, name: str) -> list[dict[str, object]]:
    return [r.physmem_fields for r in caplog.records if r.getMessage() == name]  # type: ignore[attr-defined]


def test_every_request_is_one_line_with_its_key_id(
    api: Api, caplog: pytest.LogCaptureFixture
) -> None:
    api.space()
    robot = api.post("/v1/keys", json={"role": "robot", "spaces": ["lab"]}).json()
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="physmem"):
        assert api.as_key(robot["key"]).get("/v1/spaces/lab/context").status_code == 200
        assert api.as_key("pm_wrong").get("/v1/spaces").status_code == 401
        assert api.as_key(None).get("/healthz").status_code == 200
    lines = _events(caplog, "request")
    assert [(line["method"], line["path"], line["status"], line["key"]) for line in lines] == [
        ("GET", "/v1/spaces/lab/context", 200, robot["id"]),
        ("GET", "/v1/spaces", 401, "-"),
        ("GET", "/healthz", 200, "-"),
    ]
    assert all(isinstance(line["ms"], float) and line["ms"] >= 0 for line in lines)
    assert robot["key"] not in caplog.text


def test_every_cycle_is_one_line(api: Api, caplog: pytest.LogCaptureFixture) -> None:
    api.space()
    batch = [experience(n, state={"blocked": True}) for n in range(4)]
    api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    with caplog.at_level(logging.INFO, logger="physmem"):
        report = api.post("/v1/spaces/lab/consolidate").json()
    [line] = _events(caplog, "consolidation")
    counts = ("clusters", "drafted", "promoted", "refuted", "demoted")
    assert {k: line[k] for k in counts} == {k: report[k] for k in counts}
    assert line["space"] == "lab"
    assert line["trigger"] == "manual"
    assert isinstance(line["ms"], float)


def _record(message: str, **fields: object) -> logging.LogRecord:
    logger = logging.getLogger("physmem.test")
    records: list[logging.LogRecord] = []
    logger.handle = records.append  # type: ignore[method-assign]
    logger.setLevel(logging.INFO)
    event(logger, message, **fields)
    [record] = records
    return record


def test_text_lines_are_key_value_pairs() -> None:
    record = _record("request", method="GET", path="/a b", status=200, key="-")
    line = TextFormatter().format(record)
    assert line.endswith(' INFO physmem.test request method=GET path="/a b" status=200 key=-')


def test_json_lines_carry_the_fields() -> None:
    record = _record("consolidation", space="lab", promoted=1, ms=2.5)
    line = json.loads(JsonFormatter().format(record))
    assert line["message"] == "consolidation"
    assert line["level"] == "INFO"
    assert (line["space"], line["promoted"], line["ms"]) == ("lab", 1, 2.5)


@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_a_server_asked_for_json_writes_only_json_lines(database_url: str, tmp_path: Path) -> None:
    env = {"PHYSMEM_LOG_LEVEL": "INFO", "PHYSMEM_LOG_FORMAT": "json"}
    server = Server(database_url, tmp_path, ADMIN, env).start()
    try:
        headers = {"Authorization": f"Bearer {ADMIN}"}
        httpx.get(server.url + "/v1/spaces", headers=headers).raise_for_status()
    finally:
        server.stop()
    lines = [json.loads(line) for line in server.log_path.read_text().splitlines() if line]
    requests = [line for line in lines if line["message"] == "request"]
    assert {"method": "GET", "path": "/v1/spaces", "status": 200}.items() <= requests[-1].items()
    assert requests[-1]["key"].startswith("key_")
    assert any(line["logger"].startswith("uvicorn") for line in lines)
    assert ADMIN not in server.log_path.read_text()
