"""Probes over HTTP: a principle nobody tries is offered for a targeted test, its probe's
outcome counts for it, and a stale one is dropped after a few contradicting probes."""

from __future__ import annotations

import json
from typing import Any

from tests.conftest import Api, experience

LYING = {"action_type": "insert", "lying": True}
AVOID_LYING = {
    "type": "AVOID",
    "statement": "Do not insert a brick that lies on its side.",
    "actions": ["insert"],
    "when": {"key": "lying", "op": "eq", "value": True},
    "confidence": 0.95,
    "support": 20,
}


def _context(api: Api, state: dict[str, Any] = LYING) -> dict[str, Any]:
    params = {"action_type": "insert", "state": json.dumps(state)}
    answer = api.get("/v1/spaces/lab/context", params=params)
    assert answer.status_code == 200, answer.text
    return dict(answer.json())


def _end_episodes(api: Api, first: int, count: int) -> None:
    for n in range(first, first + count):
        assert api.post(f"/v1/spaces/lab/episodes/{n}/end", json={"success": True}).is_success


def test_an_untried_principle_is_probed_once_per_revision(api: Api) -> None:
    api.space(probe_after_episodes=3)
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    assert _context(api)["probes"] == []  # tried (vouched for) just now
    _end_episodes(api, 0, 3)
    answer = _context(api)
    (probe,) = answer["probes"]
    assert probe == {
        "rule_id": rid,
        "action_type": "insert",
        "statement": AVOID_LYING["statement"],
        "reason": "not tried for 3 episodes",
    }
    assert "## Test once (to check it still holds)" in answer["prompt_block"]
    assert answer["principles"][0]["id"] == rid  # still served as a principle
    assert _context(api)["probes"] == []  # not again before a cycle has judged it
    assert _context(api, {"action_type": "insert", "lying": False})["probes"] == []


def test_contradicting_probes_demote_a_stale_principle(api: Api) -> None:
    api.space(probe_after_episodes=2)
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    _end_episodes(api, 0, 2)
    probes = 0
    for n in range(10):
        answer = _context(api)
        if not answer["principles"]:
            break
        if answer["probes"]:
            probes += 1
            # The physics changed: a lying brick now goes in.
            body = experience(n, success=True, state=LYING, episode="p", probe_of=rid)
            assert api.post("/v1/spaces/lab/experiences", json=body).status_code == 201
        api.post("/v1/spaces/lab/consolidate")
    assert probes == 3  # demote_contradictions: three contradicting probes, one per cycle
    rule = api.get(f"/v1/spaces/lab/hypotheses/{rid}").json()
    assert rule["tier"] == "hypothesis"
    assert api.get("/v1/spaces/lab/stats").json()["tiers"]["probes_taken"] == 3


def test_a_confirming_probe_goes_quiet(api: Api) -> None:
    api.space(probe_after_episodes=2)
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    _end_episodes(api, 0, 2)
    assert _context(api)["probes"]
    body = experience(0, success=False, state=LYING, episode="p", probe_of=rid)
    assert api.post("/v1/spaces/lab/experiences", json=body).status_code == 201
    api.post("/v1/spaces/lab/consolidate")
    assert _context(api)["probes"] == []
    assert api.get(f"/v1/spaces/lab/principles/{rid}").json()["support"] == 21


def test_probes_stay_within_their_share_of_reads(api: Api) -> None:
    api.space(probe_after_episodes=1, probe_share=0.05)
    for n in range(12):
        rule = {**AVOID_LYING, "statement": f"rule {n}", "when": {"key": f"k{n}", "op": "exists"}}
        assert api.post("/v1/spaces/lab/principles", json=rule).status_code == 201
    _end_episodes(api, 0, 2)
    state = {"action_type": "insert", **{f"k{n}": 1 for n in range(12)}}
    carried = sum(bool(_context(api, state)["probes"]) for _ in range(100))
    assert carried == 5


def test_no_probes_when_switched_off_and_unknown_probe_targets(api: Api) -> None:
    api.space(probes=False, probe_after_episodes=1)
    api.post("/v1/spaces/lab/principles", json=AVOID_LYING)
    _end_episodes(api, 0, 3)
    assert _context(api)["probes"] == []
    answer = api.post("/v1/spaces/lab/experiences", json=experience(0, probe_of="nope"))
    assert answer.status_code == 422
    assert "probe_of: no rule 'nope'" in answer.json()["detail"]


def test_a_listing_says_which_principles_are_due_a_probe(api: Api) -> None:
    api.space(probe_after_episodes=3)
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    turned = {"key": "turned", "op": "eq", "value": True}
    pinned = api.post(
        "/v1/spaces/lab/principles", json={**AVOID_LYING, "when": turned, "pinned": True}
    )
    assert pinned.status_code == 201, pinned.text
    pinned = pinned.json()
    hypothesis = {**AVOID_LYING, "when": {"key": "tall", "op": "eq", "value": True}}
    assert api.post("/v1/spaces/lab/hypotheses", json={**hypothesis, "confidence": None}).is_success

    def due(plural: str) -> dict[str, Any]:
        items = api.get(f"/v1/spaces/lab/{plural}").json()["items"]
        return {rule["id"]: rule["probe_due"] for rule in items}

    assert set(due("principles").values()) == {None}
    _end_episodes(api, 0, 3)
    assert due("principles") == {rid: "not tried for 3 episodes", pinned["id"]: None}
    assert api.get(f"/v1/spaces/lab/principles/{rid}").json()["probe_due"] == (
        "not tried for 3 episodes"
    )
    assert set(due("hypotheses").values()) == {None}  # probes test principles only
    # The history of a rule does not carry it: it is the clock's view, not a change.
    (created,) = api.get(f"/v1/spaces/lab/principles/{rid}/history").json()["items"]
    assert "probe_due" not in created["after"]
    assert api.patch("/v1/spaces/lab", json={"config": {"probes": False}}).is_success
    assert set(due("principles").values()) == {None}
