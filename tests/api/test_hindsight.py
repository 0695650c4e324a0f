"""Consequences over HTTP: caused_by links, links the service infers, eventual outcomes, and
what a late consequence does to an earlier experience and to the rules judged on it."""

from __future__ import annotations

from typing import Any

from tests.conftest import Api, experience


def _stored(api: Api, space: str = "lab", **params: Any) -> dict[str, dict[str, Any]]:
    items = api.get(f"/v1/spaces/{space}/experiences", params={"limit": 500, **params}).json()
    return {item["client_id"]: item for item in items["items"]}


def test_caused_by_links_and_eventual_outcomes(api: Api) -> None:
    api.space()
    pick = experience(0, action="pick", success=True)
    insert = experience(1, success=True, caused_by=[pick["client_id"]])
    later = experience(2, success=False, caused_by=[insert["client_id"]])
    assert api.post("/v1/spaces/lab/experiences", json={"experiences": [pick, insert]}).is_success
    assert api.post("/v1/spaces/lab/experiences", json=later).status_code == 201
    stored = _stored(api)
    p, i, f = (stored[x["client_id"]] for x in (pick, insert, later))
    assert f["caused_by"] == [i["id"]]
    assert i["caused_by"] == [p["id"]]
    assert i["consequences"] == [f["id"]]
    assert p["consequences"] == [i["id"]]
    # The insert worked, but what it caused failed: so did it, and the pick before it.
    assert (i["outcome"]["success"], i["eventual_success"]) == (True, False)
    assert (p["outcome"]["success"], p["eventual_success"]) == (True, False)
    assert f["eventual_success"] is False
    stats = api.get("/v1/spaces/lab/stats").json()
    assert stats["tiers"]["consequences"] == 2
    assert stats["tiers"]["consequences_inferred"] == 0


def test_bad_links_are_rejected_and_nothing_is_stored(api: Api) -> None:
    api.space()
    first = experience(0, success=True)
    assert api.post("/v1/spaces/lab/experiences", json=first).status_code == 201
    cases = [
        # Not an experience of the space.
        (
            [experience(1, success=True), experience(2, caused_by=["nobody"])],
            "experiences[1].caused_by: 'nobody'",
        ),
        # Another episode.
        (
            [experience(1, episode="2", caused_by=[first["client_id"]])],
            "no earlier experience of episode '2'",
        ),
        # Later in the same request, and round in a cycle.
        (
            [
                experience(1, caused_by=["r1-e1-s2"]),
                experience(2, caused_by=["r1-e1-s1"]),
            ],
            "cycle",
        ),
        ([experience(1, caused_by=["r1-e1-s1"])], "cycle"),
        (
            [experience(1, caused_by=["r1-e1-s2"]), experience(2)],
            "comes later in the request",
        ),
    ]
    for items, words in cases:
        answer = api.post("/v1/spaces/lab/experiences", json={"experiences": items})
        assert answer.status_code == 422, answer.text
        assert words in answer.json()["detail"], answer.json()["detail"]
    assert list(_stored(api)) == [first["client_id"]]
    single = api.post("/v1/spaces/lab/experiences", json=experience(5, caused_by=["nobody"]))
    assert single.status_code == 422
    assert single.json()["detail"].startswith("caused_by: 'nobody'")


def test_the_service_infers_links_in_hindsight(api: Api) -> None:
    api.space(hindsight={"blame_key": "blocked_by", "object_key": "color"})

    def step(n: int, action: str, color: str, success: bool, blocked: list[str]) -> Any:
        state = {"action_type": action, "color": color, "blocked_by": blocked}
        body = experience(n, action=action, success=success, state=state)
        body["action"]["args"] = {"color": color}
        return body

    items = [
        step(0, "insert", "green", True, []),  # goes in too early
        step(1, "pick", "green", False, []),  # a failure that names nothing: no link
        step(2, "insert", "blue", True, []),
        step(3, "insert", "red", False, ["green", "yellow"]),  # green is in the way
    ]
    answer = api.post("/v1/spaces/lab/experiences", json={"experiences": items})
    assert answer.status_code == 201, answer.text
    stored = _stored(api)
    green, blue, red = stored["r1-e1-s0"], stored["r1-e1-s2"], stored["r1-e1-s3"]
    assert red["caused_by"] == [green["id"]]
    assert green["eventual_success"] is False
    assert blue["eventual_success"] is True
    assert stored["r1-e1-s1"]["caused_by"] == []
    # An explicit caused_by wins over the inferred link.
    explicit = step(4, "insert", "red", False, ["green"])
    explicit["caused_by"] = ["r1-e1-s2"]
    assert api.post("/v1/spaces/lab/experiences", json=explicit).status_code == 201
    assert _stored(api)["r1-e1-s4"]["caused_by"] == [blue["id"]]
    tiers = api.get("/v1/spaces/lab/stats").json()["tiers"]
    assert (tiers["consequences"], tiers["consequences_inferred"]) == (2, 1)


def test_a_late_consequence_makes_an_earlier_success_a_surprise_and_rejudges_rules(
    api: Api,
) -> None:
    api.space()
    # A principle that says inserting while dependencies are pending works.
    rule = {
        "type": "PREFER",
        "statement": "Insert whenever you like.",
        "actions": ["insert"],
        "when": {"key": "pending", "op": "eq", "value": True},
        "confidence": 0.9,
    }
    rid = api.post("/v1/spaces/lab/principles", json=rule).json()["id"]
    state = {"action_type": "insert", "pending": True}
    early = experience(0, success=True, state=state)
    recorded = api.post("/v1/spaces/lab/experiences", json=early).json()
    assert (recorded["rho"], recorded["surprise"]) == (1.0, False)
    api.post("/v1/spaces/lab/consolidate")
    judged = api.get(f"/v1/spaces/lab/principles/{rid}").json()
    assert (judged["support"], judged["contradict"]) == (1, 0)
    # Steps later the damage shows.
    late = experience(1, action="pick", success=False, caused_by=[early["client_id"]])
    assert api.post("/v1/spaces/lab/experiences", json=late).status_code == 201
    again = _stored(api)[early["client_id"]]
    assert (again["eventual_success"], again["rho"], again["surprise"]) == (False, 0.0, True)
    api.post("/v1/spaces/lab/consolidate")
    judged = api.get(f"/v1/spaces/lab/principles/{rid}").json()
    assert (judged["support"], judged["contradict"]) == (0, 1)
    # Nothing is taken back twice.
    api.post("/v1/spaces/lab/consolidate")
    assert api.get(f"/v1/spaces/lab/principles/{rid}").json()["contradict"] == 1


def test_a_retry_with_links_is_a_replay(api: Api) -> None:
    api.space()
    first = experience(0, success=True)
    second = experience(1, success=False, caused_by=[first["client_id"]])
    body = {"experiences": [first, second]}
    assert api.post("/v1/spaces/lab/experiences", json=body).status_code == 201
    again = api.post("/v1/spaces/lab/experiences", json=body)
    assert again.status_code == 200
    assert api.get("/v1/spaces/lab/stats").json()["tiers"]["consequences"] == 1


def test_taking_a_brick_out_again_undoes_its_insert(api: Api) -> None:
    api.space()
    insert = experience(0, success=True)
    removal = experience(1, action="pick", success=True, undoes=[insert["client_id"]])
    body = {"experiences": [insert, removal]}
    assert api.post("/v1/spaces/lab/experiences", json=body).status_code == 201
    stored = _stored(api)
    first, second = stored[insert["client_id"]], stored[removal["client_id"]]
    assert second["undoes"] == [first["id"]]
    assert second["caused_by"] == []
    assert first["consequences"] == [second["id"]]
    assert (first["eventual_success"], second["eventual_success"]) == (False, True)
