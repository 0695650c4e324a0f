"""Operator edits: create, patch, move between tiers, retire, delete; ETags and history."""

from __future__ import annotations

from typing import Any

from tests.conftest import Api, experience

RULE: dict[str, Any] = {
    "type": "AVOID",
    "statement": "Do not place heavy boxes on layer 3 or higher.",
    "actions": ["place"],
    "when": {
        "all": [
            {"key": "weight", "op": "eq", "value": "heavy"},
            {"key": "layer", "op": "ge", "value": 3},
        ]
    },
    "confidence": 0.9,
}
BASE = "/v1/spaces/lab/principles"


def test_create_read_and_defaults(api: Api) -> None:
    api.space()
    created = api.post(BASE, json=RULE)
    assert created.status_code == 201
    body = created.json()
    assert body["tier"] == "principle"
    assert body["status"] == "active"
    assert body["expect"] == "failure"
    assert body["confidence_tier"] == "HIGH"
    assert body["source"] == "operator"
    assert body["version"] == 1
    got = api.get(f"{BASE}/{body['id']}")
    assert got.json() == body
    assert got.headers["etag"] == created.headers["etag"]
    hypothesis = api.post(
        "/v1/spaces/lab/hypotheses", json={**RULE, "confidence": None, "actions": ["lift"]}
    ).json()
    assert hypothesis["tier"] == "hypothesis"
    assert hypothesis["status"] == "testing"
    assert hypothesis["confidence"] == 0.5
    assert api.get(f"{BASE}/{hypothesis['id']}").status_code == 404


def test_typed_expectations_are_checked(api: Api) -> None:
    api.space()
    wrong = api.post(BASE, json={**RULE, "expect": "success"})
    assert wrong.status_code == 422
    assert "an AVOID rule expects failure" in wrong.text
    general = api.post(
        BASE, json={"type": "GENERAL", "statement": "Go slowly.", "expect": "failure"}
    )
    assert general.status_code == 422
    compare = api.post(
        BASE, json={"type": "COMPARE", "statement": "Slow beats fast.", "actions": ["push"]}
    )
    assert compare.status_code == 422
    assert "two arms" in compare.text
    ok = api.post(
        BASE,
        json={
            "type": "COMPARE",
            "statement": "Slow pushes work, fast ones rebound.",
            "actions": ["push"],
            "arms": [
                {"when": {"key": "speed", "op": "gt", "value": 1}, "expect": "failure"},
                {"when": {"key": "speed", "op": "le", "value": 1}, "expect": "success"},
            ],
        },
    )
    assert ok.status_code == 201, ok.text


def test_bad_predicate_gets_the_path_of_the_error(api: Api) -> None:
    api.space()
    bad = {
        **RULE,
        "when": {
            "all": [
                {"key": "weight", "op": "eq", "value": "heavy"},
                {"key": "layer", "op": "atleast", "value": 3},
            ]
        },
    }
    response = api.post(BASE, json=bad)
    assert response.status_code == 422
    assert "when.all[1].op" in response.text
    assert "atleast" in response.text


def test_duplicate_rule_is_a_conflict(api: Api) -> None:
    api.space()
    first = api.post(BASE, json=RULE).json()
    reordered = {
        **RULE,
        "statement": "Heavy boxes fall from high layers.",
        "when": {"all": list(reversed(RULE["when"]["all"]))},
    }
    response = api.post(BASE, json=reordered)
    assert response.status_code == 409
    assert first["id"] in response.json()["detail"]


def test_if_match_guards_against_lost_updates(api: Api) -> None:
    api.space()
    created = api.post(BASE, json=RULE)
    pid, etag = created.json()["id"], created.headers["etag"]
    first = api.patch(f"{BASE}/{pid}", json={"confidence": 0.95}, headers={"If-Match": etag})
    assert first.status_code == 200
    assert first.json()["version"] == 2
    assert first.headers["etag"] != etag
    stale = api.patch(f"{BASE}/{pid}", json={"confidence": 0.5}, headers={"If-Match": etag})
    assert stale.status_code == 412
    assert api.get(f"{BASE}/{pid}").json()["confidence"] == 0.95
    assert api.delete(f"{BASE}/{pid}", headers={"If-Match": etag}).status_code == 412
    star = api.patch(f"{BASE}/{pid}", json={"importance": 0.5}, headers={"If-Match": "*"})
    assert star.status_code == 200


def test_every_change_is_in_history(api: Api) -> None:
    api.space()
    operator_key = api.post("/v1/keys", json={"role": "operator"}).json()
    operator = api.as_key(operator_key["key"])
    pid = operator.post(BASE, json=RULE).json()["id"]
    operator.patch(f"{BASE}/{pid}", json={"statement": "Keep heavy boxes low."})
    operator.patch(f"{BASE}/{pid}", json={"status": "retired"})
    assert operator.delete(f"{BASE}/{pid}").status_code == 204
    assert operator.get(f"{BASE}/{pid}").status_code == 404
    history = operator.get(f"{BASE}/{pid}/history").json()["items"]
    assert [h["change"] for h in history] == ["create", "update", "retire", "delete"]
    assert {h["key_id"] for h in history} == {operator_key["id"]}
    assert history[0]["before"] is None
    assert history[0]["after"]["statement"] == RULE["statement"]
    assert history[1]["before"]["statement"] == RULE["statement"]
    assert history[1]["after"]["statement"] == "Keep heavy boxes low."
    assert history[2]["after"]["status"] == "retired"
    assert history[3]["after"] is None
    assert history[3]["before"]["status"] == "retired"
    assert api.get(f"{BASE}/unknown/history").status_code == 404


def test_promote_and_demote_keep_the_id(api: Api) -> None:
    api.space()
    hid = api.post(
        "/v1/spaces/lab/hypotheses", json={"type": "GENERAL", "statement": "Lift boxes from below."}
    ).json()["id"]
    promoted = api.patch(f"/v1/spaces/lab/hypotheses/{hid}", json={"status": "promoted"})
    assert promoted.status_code == 200
    assert promoted.json()["tier"] == "principle"
    assert promoted.json()["status"] == "active"
    assert api.get(f"{BASE}/{hid}").status_code == 200
    listed = api.get("/v1/spaces/lab/hypotheses", params={"status": "promoted"}).json()
    assert [h["id"] for h in listed["items"]] == [hid]
    demoted = api.patch(f"{BASE}/{hid}", json={"status": "testing"})
    assert demoted.json()["tier"] == "hypothesis"
    history = api.get(f"{BASE}/{hid}/history").json()["items"]
    assert [h["change"] for h in history] == ["create", "promote", "demote"]
    bad = api.patch(f"/v1/spaces/lab/hypotheses/{hid}", json={"status": "retired"})
    assert bad.status_code == 422


def test_lists_filter_by_status_and_action_and_page(api: Api) -> None:
    api.space()
    ids = []
    for n in range(7):
        body = {
            **RULE,
            "actions": ["place" if n % 2 else "lift"],
            "when": {"key": "layer", "op": "ge", "value": n},
        }
        ids.append(api.post(BASE, json=body).json()["id"])
    api.patch(f"{BASE}/{ids[0]}", json={"status": "retired"})
    seen: list[str] = []
    cursor = None
    while True:
        params: dict[str, Any] = {"limit": 3, **({"cursor": cursor} if cursor else {})}
        page = api.get(BASE, params=params).json()
        seen += [r["id"] for r in page["items"]]
        if (cursor := page["next_cursor"]) is None:
            break
    assert seen == ids
    active = api.get(BASE, params={"status": "active"}).json()["items"]
    assert ids[0] not in [r["id"] for r in active]
    assert len(active) == 6
    lifts = api.get(BASE, params={"action_type": "lift"}).json()["items"]
    assert [r["id"] for r in lifts] == ids[0::2]
    assert api.get(BASE, params={"status": "testing"}).status_code == 422
    assert api.get(BASE, params={"cursor": "xyz"}).status_code == 422


def test_listings_sort_across_pages_and_cursors_keep_their_order(api: Api) -> None:
    api.space()
    made = []
    for n, (confidence, support) in enumerate([(0.7, 3), (0.9, 1), (0.7, 8), (0.8, 5), (0.6, 2)]):
        when = {"key": "layer", "op": "ge", "value": n}
        body = {**RULE, "when": when, "confidence": confidence, "support": support}
        made.append(api.post(BASE, json=body).json())

    def listed(sort: str) -> list[str]:
        seen: list[str] = []
        cursor = None
        while True:
            params: dict[str, Any] = {"limit": 2, "sort": sort}
            page = api.get(BASE, params={**params, **({"cursor": cursor} if cursor else {})})
            assert page.status_code == 200, page.text
            seen += [r["id"] for r in page.json()["items"]]
            if (cursor := page.json()["next_cursor"]) is None:
                return seen

    def by(key: str) -> list[str]:
        ordered = sorted(made, key=lambda r: (r[key], r["id"]), reverse=True)
        return [r["id"] for r in ordered]

    assert listed("created") == [r["id"] for r in made]
    assert listed("confidence") == by("confidence")  # the two at 0.7 tie: the id decides
    assert listed("support") == by("support")
    api.patch(f"{BASE}/{made[2]['id']}", json={"importance": 0.3})
    assert listed("updated")[0] == made[2]["id"]
    first = api.get(BASE, params={"limit": 2, "sort": "support"}).json()
    wrong = api.get(BASE, params={"sort": "confidence", "cursor": first["next_cursor"]})
    assert wrong.status_code == 422
    assert "another sort" in wrong.text
    assert api.get(BASE, params={"sort": "importance"}).status_code == 422


def test_patch_rejects_null_and_bad_fields(api: Api) -> None:
    api.space()
    pid = api.post(BASE, json=RULE).json()["id"]
    assert api.patch(f"{BASE}/{pid}", json={"statement": None}).status_code == 422
    assert api.patch(f"{BASE}/{pid}", json={"confidence": 2}).status_code == 422
    assert api.patch(f"{BASE}/{pid}", json={"colour": "red"}).status_code == 422
    assert api.patch(f"{BASE}/nope", json={"confidence": 0.1}).status_code == 404


def _end(api: Api, *episodes: str) -> None:
    for episode in episodes:
        assert api.post(f"/v1/spaces/lab/episodes/{episode}/end", json={"success": True}).is_success


def test_an_importance_edit_is_not_decayed_at_once(api: Api) -> None:
    api.space(decay_gamma=0.5, retire_importance=0.01)
    rule = api.post(BASE, json=RULE).json()
    _end(api, "1", "2", "3")
    assert api.get(f"{BASE}/{rule['id']}").json()["importance"] == 0.125
    edited = api.patch(f"{BASE}/{rule['id']}", json={"importance": 0.9}).json()
    assert edited["importance"] == 0.9
    assert api.get(f"{BASE}/{rule['id']}").json()["importance"] == 0.9
    _end(api, "4")
    assert api.get(f"{BASE}/{rule['id']}").json()["importance"] == 0.45


def test_unpinning_an_old_principle_starts_its_decay_then(api: Api) -> None:
    api.space(decay_gamma=0.5, retire_importance=0.2)
    rule = api.post(BASE, json={**RULE, "pinned": True}).json()
    _end(api, *(str(n) for n in range(1, 9)))
    assert api.get(f"{BASE}/{rule['id']}").json()["importance"] == 1.0
    api.patch(f"{BASE}/{rule['id']}", json={"pinned": False})
    _end(api, "9")
    after = api.get(f"{BASE}/{rule['id']}").json()
    assert (after["status"], after["importance"]) == ("active", 0.5)


def test_every_change_a_client_can_see_changes_the_etag(api: Api) -> None:
    api.space()
    rule = api.post(BASE, json=RULE).json()
    path = f"{BASE}/{rule['id']}"
    read = api.get(path)
    # A robot's experience that the rule anticipated reinforces it (no operator edit).
    state = {"weight": "heavy", "layer": 4}
    recorded = api.post(
        "/v1/spaces/lab/experiences", json=experience(1, action="place", state=state)
    )
    assert recorded.json()["rho"] == 1.0
    again = api.get(path)
    assert again.json()["reinforcements"] == 1
    assert again.headers["etag"] != read.headers["etag"]
    stale = api.patch(path, json={"confidence": 0.5}, headers={"If-Match": read.headers["etag"]})
    assert stale.status_code == 412
    # Ending an episode decays it: what a client reads changes, and so does the ETag.
    _end(api, "1", "2")
    decayed = api.get(path)
    assert decayed.json()["importance"] < again.json()["importance"]
    assert decayed.headers["etag"] != again.headers["etag"]
    assert (
        api.patch(
            path, json={"confidence": 0.5}, headers={"If-Match": again.headers["etag"]}
        ).status_code
        == 412
    )
    fresh = api.patch(path, json={"confidence": 0.5}, headers={"If-Match": decayed.headers["etag"]})
    assert fresh.status_code == 200
    assert api.get(path).headers["etag"] == fresh.headers["etag"]
