"""Demotion on record: the experience that gives a principle its ``demote_contradictions``-th
contradiction among its last ``demote_window`` matching ones demotes it in the same write, so
the next context read no longer serves it, with no cycle in between."""

from __future__ import annotations

import json
from typing import Any

from tests.api.test_probes import AVOID_LYING, LYING
from tests.conftest import Api, experience


def _principles(api: Api) -> list[str]:
    params = {"action_type": "insert", "state": json.dumps(LYING)}
    answer = api.get("/v1/spaces/lab/context", params=params)
    assert answer.status_code == 200, answer.text
    return [rule["id"] for rule in answer.json()["principles"]]


def _record(api: Api, n: int, success: bool, **extra: Any) -> dict[str, Any]:
    body = experience(n, success=success, state=LYING, episode="d", **extra)
    answer = api.post("/v1/spaces/lab/experiences", json=body)
    assert answer.status_code == 201, answer.text
    return dict(answer.json())


def test_the_third_contradiction_demotes_at_once(api: Api) -> None:
    api.space()
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    answers = [_record(api, n, success=True) for n in range(3)]  # lying bricks now go in
    assert [a["demoted"] for a in answers] == [[], [], [rid]]
    assert _principles(api) == []
    rule = api.get(f"/v1/spaces/lab/hypotheses/{rid}").json()
    assert (rule["tier"], rule["status"]) == ("hypothesis", "testing")
    history = api.get(f"/v1/spaces/lab/hypotheses/{rid}/history").json()["items"]
    assert [h["change"] for h in history][-1] == "demote"
    # The next cycle attributes the three to the rule as the hypothesis it now is.
    assert api.post("/v1/spaces/lab/consolidate").json()["promoted"] == 0
    after = api.get(f"/v1/spaces/lab/hypotheses/{rid}").json()
    assert after["contradict"] >= 3
    assert after["tier"] == "hypothesis"


def test_in_one_batch_the_experience_that_tips_it_says_so(api: Api) -> None:
    api.space()
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    items = [experience(n, success=True, state=LYING, episode="d") for n in range(4)]
    answer = api.post("/v1/spaces/lab/experiences", json={"experiences": items})
    assert answer.status_code == 201, answer.text
    assert [i["demoted"] for i in answer.json()["items"]] == [[], [], [rid], []]
    assert _principles(api) == []


def test_agreement_since_the_last_cycle_counts_against_demotion(api: Api) -> None:
    api.space()
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    # Not yet attributed by any cycle: the window is read from the stored experiences.
    outcomes = [True, False, False, False, True, True]  # success contradicts the AVOID
    answers = [_record(api, n, success=s) for n, s in enumerate(outcomes)]
    assert all(a["demoted"] == [] for a in answers)  # at most 2 of any last 5 contradict
    assert _principles(api) == [rid]
    # Its last five now: agreed, agreed, contradicted, contradicted, and this third one.
    assert _record(api, 6, success=True)["demoted"] == [rid]


def test_pinned_principles_and_spaces_without_verification_keep_them(api: Api) -> None:
    api.space()
    pinned = api.post("/v1/spaces/lab/principles", json={**AVOID_LYING, "pinned": True}).json()
    assert all(_record(api, n, success=True)["demoted"] == [] for n in range(4))
    assert _principles(api) == [pinned["id"]]

    api.space("plain", verification=False)
    rid = api.post("/v1/spaces/plain/principles", json=AVOID_LYING).json()["id"]
    for n in range(4):
        body = experience(n, success=True, state=LYING, episode="d")
        answer = api.post("/v1/spaces/plain/experiences", json=body)
        assert answer.json()["demoted"] == []
    assert api.get(f"/v1/spaces/plain/principles/{rid}").json()["tier"] == "principle"


def test_a_replay_answers_as_first_recorded_and_demotes_nothing_twice(api: Api) -> None:
    api.space()
    rid = api.post("/v1/spaces/lab/principles", json=AVOID_LYING).json()["id"]
    for n in range(3):
        _record(api, n, success=True)
    again = api.post(
        "/v1/spaces/lab/experiences", json=experience(2, success=True, state=LYING, episode="d")
    )
    assert again.status_code == 200, again.text
    assert again.json()["demoted"] == []
    history = api.get(f"/v1/spaces/lab/hypotheses/{rid}/history").json()["items"]
    assert [h["change"] for h in history].count("demote") == 1
