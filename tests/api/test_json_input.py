"""What every JSON input may hold: bounded nesting, finite numbers, text every backend stores.
Anything else is a 422 naming where it is, never a RecursionError, a database error or an
unrenderable answer (a 500), and nothing of it is stored for a later read to choke on."""

from __future__ import annotations

import base64
import json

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
    detail = response.json()["detail"]
    assert detail.startswith("state.a[0]" if levels < 1000 else "state:")
    assert detail.endswith(": nested deeper than 4 levels")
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
    [error] = response.json()["detail"]
    assert (error["loc"], error["msg"]) == (["body"], "nested deeper than 64 levels")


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


STEP = '{"episode": "1", "action": {"type": "pick"}, "outcome": {"success": true}, '


@pytest.mark.parametrize(
    ("body", "where", "message"),
    [
        (STEP + '"symbolic_state": {"a": "x\\u0000y"}}', ["symbolic_state", "a"], "NUL"),
        (STEP + '"context": {"k\\u0000": 1}}', ["context", "k\x00"], "NUL"),
        (STEP + '"symbolic_state": {"a": "\\ud800"}}', ["symbolic_state", "a"], "surrogate"),
        (STEP + '"symbolic_state": {"a": [1, NaN]}}', ["symbolic_state", "a", 1], "finite"),
        (STEP + '"symbolic_state": {"a": 1e400}}', ["symbolic_state", "a"], "finite"),
        (
            '{"episode": "1", "action": {"type": "pick"}, "outcome": {"success": true, '
            '"reward": -Infinity}}',
            ["outcome", "reward"],
            "finite",
        ),
    ],
)
def test_text_and_numbers_no_backend_can_store_are_a_422(
    api: Api, body: str, where: list[object], message: str
) -> None:
    api.space()
    response = api.post(
        "/v1/spaces/lab/experiences", content=body, headers={"content-type": "application/json"}
    )
    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body", *where]
    assert message in error["msg"]
    assert api.get("/v1/spaces/lab/experiences").json()["items"] == []
    # Text that is merely unusual is fine: an emoji is a surrogate pair, and a backslash is
    # just a backslash.
    fine = STEP + '"symbolic_state": {"a": "\\ud83d\\ude00", "b": "\\\\u0000"}}'
    stored = api.post(
        "/v1/spaces/lab/experiences", content=fine, headers={"content-type": "application/json"}
    )
    assert stored.status_code == 201, stored.text
    [item] = api.get("/v1/spaces/lab/experiences").json()["items"]
    assert item["symbolic_state"] == {"a": "\U0001f600", "b": "\\u0000"}


def test_a_rule_or_a_state_with_nan_or_nul_is_a_422(api: Api) -> None:
    api.space()
    rule = '{"type": "AVOID", "statement": "s", "when": {"key": "a", "op": "eq", "value": NaN}}'
    response = api.post(
        "/v1/spaces/lab/principles", content=rule, headers={"content-type": "application/json"}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "when", "value"]
    for state, detail in (
        ('{"a": NaN}', "state.a: must be a finite number"),
        ('{"a": "\\u0000"}', "state.a: contains a NUL character"),
    ):
        answer = api.get("/v1/spaces/lab/context", params={"state": state})
        assert (answer.status_code, answer.json()["detail"]) == (422, detail)


@pytest.mark.parametrize(
    "url",
    [
        "/v1/spaces/lab%00",
        "/v1/spaces/lab/experiences?action_type=pick%00",
        "/v1/spaces/lab/principles/r%001",
    ],
)
def test_a_url_with_a_nul_is_a_422(api: Api, url: str) -> None:
    api.space()
    response = api.get(url)
    assert response.status_code == 422
    assert response.json()["detail"] == "the URL contains a NUL character"


@pytest.mark.parametrize(
    ("path", "content_type"),
    [
        ("/v1/spaces", "application/x-www-form-urlencoded"),
        ("/v1/spaces/lab/experiences", "application/x-www-form-urlencoded"),
        ("/v1/keys", "text/plain"),
    ],
)
def test_a_body_not_sent_as_json_is_told_to_be(api: Api, path: str, content_type: str) -> None:
    api.space()
    # What `curl -d '{...}'` sends without -H 'Content-Type: application/json'.
    response = api.post(path, content='{"name": "x"}', headers={"content-type": content_type})
    assert response.status_code == 422, response.text
    [error] = response.json()["detail"]
    assert error["loc"] == ["body"]
    assert "Content-Type: application/json" in error["msg"]
    assert content_type in error["msg"]
    # Who is asking is settled first: without a key it is a 401, as for any other body.
    anonymous = api.as_key(None).post(path, content="{}", headers={"content-type": content_type})
    assert anonymous.status_code == 401


def test_a_json_media_type_with_parameters_or_a_suffix_is_json(api: Api) -> None:
    for n, content_type in enumerate(("application/json; charset=utf-8", "application/x+json")):
        body = json.dumps({"name": f"lab-{n}", "task": {"name": "t"}})
        response = api.post("/v1/spaces", content=body, headers={"content-type": content_type})
        assert response.status_code == 201, (content_type, response.text)
