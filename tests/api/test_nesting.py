"""Every JSON input is bounded in depth: deep nesting is a 422 naming the field, never a
RecursionError and a 500, and nothing deep is stored for a later read to choke on."""

from __future__ import annotations

import base64

import pytest

from tests.conftest import Api


def _nest(levels: int) -> str:
    return "[" * levels + "]" * levels


@pytest.mark.parametrize("levels", [5, 900, 1990])
def test_a_deep_state_on_the_context_route_is_a_422(api: Api, levels: int) -> None:
    api.space()
    state = '{"a":' + _nest(levels) + "}"
    response = api.get("/v1/spaces/lab/context", params={"state": state[:4000]})
    assert response.status_code == 422, response.text
    assert response.json()["detail"] == "state: nested deeper than 4 levels"
    shallow = api.get("/v1/spaces/lab/context", params={"state": '{"a": {"b": [1]}}'})
    assert shallow.status_code == 200


@pytest.mark.parametrize("levels", [50, 1500])
def test_a_deep_cursor_is_a_422(api: Api, levels: int) -> None:
    cursor = base64.urlsafe_b64encode(_nest(levels).encode()).decode()
    response = api.get("/v1/spaces", params={"cursor": cursor})
    assert response.status_code == 422
    assert "cursor" in response.text


@pytest.mark.parametrize("levels", [2000, 100_000])
def test_a_body_too_deep_to_parse_is_a_422(api: Api, levels: int) -> None:
    api.space()
    response = api.post(
        "/v1/spaces/lab/experiences",
        content=_nest(levels),
        headers={"content-type": "application/json"},
    )
    assert response.status_code == 422
    assert "nested too deeply" in response.json()["detail"]


def test_imported_history_is_bounded_and_export_still_answers(api: Api) -> None:
    api.space()
    deep = '{"a":' + _nest(900) + "}"
    body = (
        '{"history": [{"rule_id": "r1", "change": "update", '
        f'"at": "2026-01-01T00:00:00Z", "before": {deep}}}]}}'
    )
    response = api.post(
        "/v1/spaces/lab/import", content=body, headers={"content-type": "application/json"}
    )
    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", "history", 0, "before"]
    assert "nested deeper than 64 levels" in error["msg"]
    assert api.get("/v1/spaces/lab/export", params={"full": True}).status_code == 200
