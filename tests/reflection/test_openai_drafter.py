"""The `openai` drafter against a real chat-completions server on loopback, through the API."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from sqlalchemy import create_engine, update

from service.models import Space
from service.settings import Settings
from tests.chat_server import Answer, ChatServer, chat_server, reply
from tests.conftest import ADMIN, Api, experience
from tests.images import png_base64

DEAD = "http://127.0.0.1:9/v1"

BLOCKED = {"key": "blocked_by", "op": "nonempty"}
GOOD = {
    "hypotheses": [
        {
            "type": "AVOID",
            "statement": "Do not insert while another piece blocks the slot.",
            "trigger_conditions": "something is listed in blocked_by",
            "evidence": "every blocked insert failed",
            "actions": ["insert"],
            "when": BLOCKED,
            "expect": "failure",
        }
    ]
}


@pytest.fixture
def chat() -> Iterator[ChatServer]:
    with chat_server() as server:
        yield server


@pytest.fixture
def app_settings(migrated: Settings, chat: ChatServer) -> Settings:
    return migrated.model_copy(update={"reflection_base_urls": [chat.base_url, DEAD]})


def _space(api: Api, chat: ChatServer, **openai: Any) -> None:
    settings = {
        "base_url": chat.base_url,
        "model": "test-model",
        "timeout_seconds": 2,
        "backoff_seconds": 0.05,
        **openai,
    }
    api.space(reflection="openai", openai=settings)


def _record(api: Api, start: int = 0, frames: bool = False) -> None:
    items = []
    for n in range(start, start + 6):
        blocked = n % 2 == 0
        observation = {"keyframes": [{"role": "before", "data": png_base64(n)}]} if frames else {}
        items.append(
            experience(
                n,
                success=not blocked,
                state={"action_type": "insert", "blocked_by": ["green"] if blocked else []},
                outcome={"success": not blocked, "fail_tag": None if not blocked else "stuck"},
                observation=observation,
            )
        )
    response = api.post("/v1/spaces/lab/experiences", json={"experiences": items})
    assert response.status_code == 201, response.text


def _consolidate(api: Api) -> dict[str, Any]:
    response = api.post("/v1/spaces/lab/consolidate")
    assert response.status_code == 200, response.text
    return dict(response.json())


def _hypotheses(api: Api) -> list[dict[str, Any]]:
    return list(api.get("/v1/spaces/lab/hypotheses").json()["items"])


def _llm(report: dict[str, Any]) -> dict[str, Any]:
    return dict(report["details"]["llm"])


def test_a_good_reply_becomes_a_hypothesis_and_its_tokens_are_counted(
    api: Api, chat: ChatServer
) -> None:
    chat.script(reply(GOOD, prompt_tokens=321, completion_tokens=55))
    _space(api, chat)
    _record(api)
    report = _consolidate(api)
    assert report["drafted"] == 1
    [made] = _hypotheses(api)
    assert made["when"] == BLOCKED
    assert made["source"] == "openai"
    assert made["statement"].startswith("Do not insert while")
    assert _llm(report)["prompt_tokens"] == 321 * len(chat.requests)
    # What the model was told: the task card, the cluster, samples, the keys and their values.
    sent = chat.requests[0]
    assert sent["model"] == "test-model"
    assert sent["response_format"] == {"type": "json_object"}
    text = chat.user_texts()[0]
    for needed in ("Task: lab", "succeeded:", "failure tags: stuck", "blocked_by", '"green"'):
        assert needed in text, needed
    stats = api.get("/v1/spaces/lab/stats").json()
    assert stats["reflection"]["prompt_tokens"] == 321 * len(chat.requests)
    assert stats["reflection"]["completion_tokens"] == 55 * len(chat.requests)
    metrics = api.get("/metrics").text
    assert f'physmem_llm_tokens_total{{kind="prompt",space="lab"}} {321 * len(chat.requests)}' in (
        metrics
    )


@pytest.mark.parametrize(
    ("answer", "reason"),
    [
        (Answer(text="I think the robot should not insert when blocked."), "not_json"),
        (
            Answer(text='{"hypotheses": [{"type": "AVOID", "statem', finish_reason="length"),
            "truncated",
        ),
        (reply({"hypotheses": [{**GOOD["hypotheses"][0], "why": "x"}]}), "unknown_field"),
        (
            reply(
                {
                    "hypotheses": [
                        {
                            **GOOD["hypotheses"][0],
                            "when": {"key": "colour", "op": "eq", "value": "g"},
                        }
                    ]
                }
            ),
            "unknown_key",
        ),
        (
            reply(
                {
                    "hypotheses": [
                        {**GOOD["hypotheses"][0], "when": {"key": "blocked_by", "op": "has"}}
                    ]
                }
            ),
            "bad_operator",
        ),
        (
            reply(
                {
                    "hypotheses": [
                        {
                            **GOOD["hypotheses"][0],
                            "when": {"key": "blocked_by", "op": "gt", "value": 1},
                        }
                    ]
                }
            ),
            "wrong_type",
        ),
        (reply({"hypotheses": [{**GOOD["hypotheses"][0], "actions": ["fly"]}]}), "unknown_action"),
        (reply({"hypotheses": [{**GOOD["hypotheses"][0], "expect": "success"}]}), "contradiction"),
        (reply([GOOD]), "bad_shape"),
        (Answer(text='{"hypotheses": ' + "[" * 5000 + "]" * 5000 + "}"), "too_deep"),
        (Answer(text='{"hypotheses": [' + '{"a":' * 70 + "1" + "}" * 70 + "]}"), "too_deep"),
        (
            Answer(
                text='{"hypotheses": [{"type": "AVOID", "statement": "s", "actions": ["insert"], '
                '"when": {"key": "blocked_by", "op": "in", "value": [NaN]}}]}'
            ),
            "not_storable",
        ),
    ],
)
def test_a_bad_reply_is_rejected_and_the_cluster_is_tried_again(
    api: Api, chat: ChatServer, answer: Answer, reason: str
) -> None:
    chat.script(answer)
    _space(api, chat)
    _record(api)
    first = _consolidate(api)
    assert first["drafted"] == 0
    assert _llm(first)["rejected"][reason] >= 1
    assert _hypotheses(api) == []  # nothing half-written
    assert api.get("/v1/spaces/lab").json()["pending_surprises"] >= 1
    assert f'physmem_llm_drafts_rejected_total{{reason="{reason}",space="lab"}}' in (
        api.get("/metrics").text
    )
    chat.script(reply(GOOD))
    second = _consolidate(api)  # no new experience: the same cluster, tried again
    assert second["drafted"] == 1
    assert [h["when"] for h in _hypotheses(api)] == [BLOCKED]


def test_429_and_500_are_retried_with_backoff(api: Api, chat: ChatServer) -> None:
    chat.script(Answer(status=429, retry_after=0.1), Answer(status=500), reply(GOOD))
    _space(api, chat, max_retries=2)
    _record(api)
    report = _consolidate(api)
    assert report["drafted"] == 1
    assert len(chat.requests) >= 3
    assert _llm(report)["failed"] == {}


def test_a_slow_endpoint_times_out_and_the_space_falls_back_to_induction(
    api: Api, chat: ChatServer
) -> None:
    chat.script(Answer(delay=1.5, text='{"hypotheses": []}'))
    _space(api, chat, timeout_seconds=0.3, max_retries=1)
    for start in (0, 10, 20):
        _record(api, start)  # enough for induction's significance test
    report = _consolidate(api)
    llm = _llm(report)
    assert llm["failed"] == {"unavailable": 1}
    assert llm["fallbacks"] >= 1
    assert report["drafted"] >= 1
    assert {h["source"] for h in _hypotheses(api)} == {"induction"}
    assert len(chat.requests) == 2  # one try and one retry, then induction for the rest


def test_without_fallback_a_dead_endpoint_drafts_nothing_and_keeps_the_news(
    api: Api, chat: ChatServer
) -> None:
    _space(api, chat, base_url=DEAD, fallback="none", max_retries=1)
    _record(api)
    report = _consolidate(api)
    assert report["drafted"] == 0
    assert _llm(report)["failed"] == {"unavailable": 1}
    assert api.get("/v1/spaces/lab").json()["pending_surprises"] >= 1
    api.patch(
        "/v1/spaces/lab", json={"config": {"openai": {"base_url": chat.base_url, "model": "m"}}}
    )
    chat.script(reply(GOOD))
    assert _consolidate(api)["drafted"] == 1


def test_a_model_that_repeats_known_rules_adds_nothing(api: Api, chat: ChatServer) -> None:
    chat.script(reply(GOOD))
    _space(api, chat)
    _record(api)
    assert _consolidate(api)["drafted"] == 1
    _record(api, start=10)
    report = _consolidate(api)
    assert report["drafted"] == 0
    assert _llm(report)["rejected"].get("repeats_known", 0) >= 1
    # One rule in all (the second batch may have promoted it already).
    principles = api.get("/v1/spaces/lab/principles").json()["items"]
    assert len(_hypotheses(api)) + len(principles) == 1
    # The prompt listed the known rule so the model could avoid it.
    assert "Do not insert while another piece blocks the slot." in chat.user_texts()[-1]


def test_keyframes_go_to_a_vision_model_within_the_cap(api: Api, chat: ChatServer) -> None:
    chat.script(reply(GOOD))
    _space(api, chat, vision=True, max_images_per_cycle=3)
    _record(api, frames=True)
    report = _consolidate(api)
    parts = [p for r in chat.requests for p in r["messages"][-1]["content"] if isinstance(p, dict)]
    images = [p for p in parts if p["type"] == "image_url"]
    assert 1 <= len(images) <= 3
    assert images[0]["image_url"]["url"].startswith("data:image/png;base64,")
    assert _llm(report)["images"] == len(images)


def test_a_model_without_vision_gets_text_only(api: Api, chat: ChatServer) -> None:
    chat.script(reply(GOOD))
    _space(api, chat)
    _record(api, frames=True)
    _consolidate(api)
    assert all(isinstance(r["messages"][-1]["content"], str) for r in chat.requests)


def test_the_key_comes_from_the_environment_and_is_never_stored(
    api: Api, chat: ChatServer, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PHYSMEM_LLM_LAB_KEY", "sk-test-secret")
    chat.script(reply(GOOD))
    _space(api, chat, api_key_env="PHYSMEM_LLM_LAB_KEY")
    _record(api)
    _consolidate(api)
    assert chat.headers[0]["Authorization"] == "Bearer sk-test-secret"
    assert "sk-test-secret" not in api.get("/v1/spaces/lab").text


def test_openai_without_its_settings_is_a_422(api: Api) -> None:
    body = {"name": "bare", "task": {"name": "bare"}, "config": {"reflection": "openai"}}
    response = api.post("/v1/spaces", json=body)
    assert response.status_code == 422
    assert "openai" in response.json()["detail"]


@pytest.mark.parametrize("name", ["PHYSMEM_ADMIN_KEY", "LAB_LLM_KEY", "PHYSMEM_LLM_", "HOME"])
def test_a_space_may_name_only_a_model_key_variable(api: Api, chat: ChatServer, name: str) -> None:
    body = {
        "name": "lab",
        "task": {"name": "lab"},
        "config": {
            "reflection": "openai",
            "openai": {"base_url": chat.base_url, "model": "m", "api_key_env": name},
        },
    }
    response = api.post("/v1/spaces", json=body)
    assert response.status_code == 422, response.text
    assert response.json()["detail"].startswith("config.openai.api_key_env: must name")
    assert "PHYSMEM_LLM_" in response.json()["detail"]


def test_no_service_setting_is_named_like_a_model_key() -> None:
    from service.reflection.endpoints import KEY_PREFIX

    assert not [n for n in Settings.model_fields if f"PHYSMEM_{n.upper()}".startswith(KEY_PREFIX)]


@pytest.mark.parametrize(
    "url",
    [
        "http://attacker.example/v1",
        "http://127.0.0.1:1/v1",  # the right host, another port
        "http://user@127.0.0.1:{port}/v1",  # credentials hide where it goes
    ],
)
def test_a_base_url_off_the_allow_list_is_a_422(api: Api, chat: ChatServer, url: str) -> None:
    openai = {"base_url": url.format(port=chat.port), "model": "m"}
    created = api.post(
        "/v1/spaces",
        json={
            "name": "lab",
            "task": {"name": "lab"},
            "config": {"reflection": "openai", "openai": openai},
        },
    )
    assert created.status_code == 422, created.text
    assert created.json()["detail"].startswith("config.openai.base_url: ")
    _space(api, chat)
    patched = api.patch("/v1/spaces/lab", json={"config": {"openai": openai}})
    assert patched.status_code == 422
    assert (
        "PHYSMEM_REFLECTION_BASE_URLS" in patched.json()["detail"]
        or "credentials" in (patched.json()["detail"])
    )


def test_without_an_allow_list_no_space_may_use_a_model(migrated: Settings) -> None:
    from fastapi.testclient import TestClient

    from service.app import create_app

    with TestClient(create_app(migrated)) as client:
        api = Api(client, ADMIN)
        response = api.post(
            "/v1/spaces",
            json={
                "name": "lab",
                "task": {"name": "lab"},
                "config": {
                    "reflection": "openai",
                    "openai": {"base_url": "http://127.0.0.1:8080/v1", "model": "m"},
                },
            },
        )
    assert response.status_code == 422
    assert "no model endpoint is allowed" in response.json()["detail"]


def _store_openai(settings: Settings, **openai: Any) -> None:
    """A config written before these checks existed, straight into the database."""
    engine = create_engine(settings.resolved_database_url())
    with engine.begin() as connection:
        config = connection.execute(Space.__table__.select()).one().config
        config["openai"] = {**config["openai"], **openai}
        connection.execute(update(Space).values(config=config))
    engine.dispose()


def test_a_stored_config_naming_the_admin_key_never_sends_it(
    api: Api, chat: ChatServer, app_settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PHYSMEM_ADMIN_KEY", ADMIN)
    chat.script(reply(GOOD))
    _space(api, chat)
    _store_openai(app_settings, api_key_env="PHYSMEM_ADMIN_KEY")
    _record(api)
    assert _consolidate(api)["drafted"] == 1
    assert chat.headers, "the endpoint was not asked"
    assert all("Authorization" not in h for h in chat.headers)


def test_a_stored_base_url_off_the_allow_list_is_never_called(
    api: Api, chat: ChatServer, app_settings: Settings
) -> None:
    with chat_server() as elsewhere:
        elsewhere.script(reply(GOOD))
        _space(api, chat, fallback="none")
        _store_openai(app_settings, base_url=elsewhere.base_url)
        _record(api)
        report = _consolidate(api)
        assert elsewhere.requests == []
    assert chat.requests == []
    assert report["drafted"] == 0
    assert set(_llm(report)["failed"]) == {"endpoint_not_allowed"}
    assert api.get("/v1/spaces/lab").json()["pending_surprises"] >= 1


def test_an_endpoint_answer_nested_too_deep_fails_only_its_cluster(
    api: Api, chat: ChatServer
) -> None:
    deep = b'{"choices": ' + b"[" * 5000 + b"]" * 5000 + b"}"
    chat.script(Answer(raw=deep))
    _space(api, chat, fallback="none")
    _record(api)
    report = _consolidate(api)  # the cycle completes and says what failed
    assert report["drafted"] == 0
    assert set(_llm(report)["failed"]) == {"bad_reply"}
    assert api.get("/v1/spaces/lab").json()["pending_surprises"] >= 1
    chat.script(reply(GOOD))
    assert _consolidate(api)["drafted"] == 1
