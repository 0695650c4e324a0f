"""Writes: single and batch, idempotent by client_id, validated, size-capped, paginated."""

from __future__ import annotations

from typing import Any

from tests.conftest import Api, experience

AVOID_BLOCKED = {
    "type": "AVOID",
    "statement": "Do not insert while the slot is blocked.",
    "actions": ["insert"],
    "when": {"key": "blocked_by", "op": "nonempty"},
    "confidence": 0.9,
}


def test_single_write_answers_rho_and_surprise(api: Api) -> None:
    api.space()
    response = api.post("/v1/spaces/lab/experiences", json=experience())
    assert response.status_code == 201
    body = response.json()
    assert body["rho"] == 0.0
    assert body["surprise"] is True
    assert body["active_rules"] == []
    assert isinstance(body["id"], int)
    assert body["client_id"] == "r1-e1-s0"


def test_retry_with_the_same_client_id_gets_the_first_answer(api: Api) -> None:
    api.space()
    first = api.post("/v1/spaces/lab/experiences", json=experience())
    again = api.post("/v1/spaces/lab/experiences", json=experience())
    assert again.status_code == 200
    assert again.headers["idempotent-replayed"] == "true"
    assert again.json() == first.json()
    assert len(api.get("/v1/spaces/lab/experiences").json()["items"]) == 1


def test_client_id_reused_with_another_body_is_a_conflict(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json=experience())
    response = api.post("/v1/spaces/lab/experiences", json=experience(success=True))
    assert response.status_code == 409
    assert "different body" in response.json()["detail"]


def test_client_ids_are_per_space(api: Api) -> None:
    api.space("a")
    api.space("b")
    assert api.post("/v1/spaces/a/experiences", json=experience()).status_code == 201
    assert api.post("/v1/spaces/b/experiences", json=experience()).status_code == 201


def test_batch_mixes_new_retried_and_repeated_items(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json=experience(0))
    batch = [experience(0), experience(1), experience(2), experience(1)]
    response = api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    assert response.status_code == 201
    items = response.json()["items"]
    assert len(items) == 4
    assert items[1] == items[3]
    assert len({i["id"] for i in items}) == 3
    again = api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    assert again.status_code == 200
    assert again.json()["items"] == items


def test_resonance_against_a_served_principle(api: Api) -> None:
    api.space()
    pid = api.post("/v1/spaces/lab/principles", json=AVOID_BLOCKED).json()["id"]
    blocked = {"action_type": "insert", "blocked_by": ["green"]}
    agreed = api.post(
        "/v1/spaces/lab/experiences", json=experience(0, success=False, state=blocked)
    ).json()
    assert agreed["rho"] == 1.0
    assert not agreed["surprise"]
    assert agreed["active_rules"] == [pid]
    surprised = api.post(
        "/v1/spaces/lab/experiences", json=experience(1, success=True, state=blocked)
    ).json()
    assert surprised["rho"] == 0.0
    assert surprised["surprise"]
    free = api.post(
        "/v1/spaces/lab/experiences", json=experience(2, success=True, state={"blocked_by": []})
    ).json()
    assert free["active_rules"] == []
    assert free["rho"] == 0.0
    stats = api.get("/v1/spaces/lab/stats").json()
    assert stats["pending_surprises"] == 2


def test_applied_rules_are_the_active_set(api: Api) -> None:
    api.space()
    avoid = api.post("/v1/spaces/lab/principles", json=AVOID_BLOCKED).json()["id"]
    prefer = api.post(
        "/v1/spaces/lab/principles",
        json={
            "type": "PREFER",
            "statement": "Insert when nothing blocks.",
            "actions": ["insert"],
            "when": {"key": "blocked_by", "op": "empty"},
        },
    ).json()["id"]
    state = {"blocked_by": []}
    body = experience(0, success=True, state=state, applied_principles=[prefer, avoid, "gone"])
    answer = api.post("/v1/spaces/lab/experiences", json=body).json()
    # The AVOID rule was applied but says nothing about an unblocked insert; "gone" is unknown.
    assert answer["active_rules"] == [prefer]
    assert answer["rho"] == 1.0


def test_invalid_body_names_the_field(api: Api) -> None:
    api.space()
    bad = experience()
    bad["outcome"] = {"success": "perhaps"}
    response = api.post("/v1/spaces/lab/experiences", json=bad)
    assert response.status_code == 422
    locations = [e["loc"] for e in response.json()["detail"]]
    assert locations == [["body", "outcome", "success"]]
    batch = api.post("/v1/spaces/lab/experiences", json={"experiences": [experience(), bad]})
    assert batch.status_code == 422
    locations = [e["loc"] for e in batch.json()["detail"]]
    assert locations == [["body", "experiences", 1, "outcome", "success"]]
    typo = {**experience(), "symbolic_sate": {}}
    response = api.post("/v1/spaces/lab/experiences", json=typo)
    assert response.status_code == 422
    assert "symbolic_sate" in response.text


def test_symbolic_state_is_bounded(api: Api) -> None:
    api.space()
    deep: dict[str, Any] = {"a": {"b": {"c": {"d": {"e": 1}}}}}
    for state in (deep, {f"k{i}": i for i in range(300)}, {"s": "x" * 3000}):
        response = api.post("/v1/spaces/lab/experiences", json=experience(state=state))
        assert response.status_code == 422, state.keys()
        assert "symbolic_state" in response.text


def test_oversize_body_is_413(api: Api) -> None:
    api.space()
    huge = experience(context={"blob": "x" * 1900} | {f"k{i}": "y" * 1900 for i in range(600)})
    response = api.post("/v1/spaces/lab/experiences", json=huge)
    assert response.status_code == 413
    assert "larger than" in response.json()["detail"]


def test_batch_over_the_cap_is_422(api: Api) -> None:
    api.space()
    batch = [experience(i) for i in range(1001)]
    response = api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    assert response.status_code in (413, 422)


def test_unknown_space_is_404(api: Api) -> None:
    assert api.post("/v1/spaces/nope/experiences", json=experience()).status_code == 404
    assert api.get("/v1/spaces/nope/experiences").status_code == 404


def test_list_filters_and_pages(api: Api) -> None:
    api.space()
    batch = [
        experience(i, success=i % 2 == 0, episode=str(i // 4), action="insert" if i % 3 else "pick")
        for i in range(12)
    ]
    api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    seen: list[int] = []
    cursor = None
    while True:
        params: dict[str, Any] = {"limit": 5, **({"cursor": cursor} if cursor else {})}
        page = api.get("/v1/spaces/lab/experiences", params=params).json()
        seen += [e["id"] for e in page["items"]]
        cursor = page["next_cursor"]
        if cursor is None:
            break
    assert len(seen) == 12
    assert seen == sorted(seen)
    picks = api.get("/v1/spaces/lab/experiences", params={"action_type": "pick"}).json()
    assert {e["action"]["type"] for e in picks["items"]} == {"pick"}
    assert len(picks["items"]) == 4
    wins = api.get("/v1/spaces/lab/experiences", params={"success": True, "episode": "1"}).json()
    assert [e["step"] for e in wins["items"]] == [4, 6]
    unfolded = api.get("/v1/spaces/lab/experiences", params={"folded": False}).json()
    assert len(unfolded["items"]) == 12


def test_bad_cursor_is_422(api: Api) -> None:
    api.space()
    for cursor in ("!!!", "bm90IGpzb24", "InN0cmluZyI"):
        response = api.get("/v1/spaces/lab/experiences", params={"cursor": cursor})
        assert response.status_code == 422, cursor
