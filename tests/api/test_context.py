"""Context: rules filtered by action and predicate, ranked, and the prompt block."""

from __future__ import annotations

import json
from typing import Any

from service.embedding import hashing
from service.loop.retrieval import score
from tests.conftest import Api


def principle(api: Api, statement: str, confidence: float, **fields: Any) -> str:
    body = {
        "type": "AVOID",
        "statement": statement,
        "actions": ["insert"],
        "confidence": confidence,
        **fields,
    }
    response = api.post("/v1/spaces/lab/principles", json=body)
    assert response.status_code == 201, response.text
    return str(response.json()["id"])


def context(api: Api, **params: Any) -> dict[str, Any]:
    if "state" in params:
        params["state"] = json.dumps(params["state"])
    response = api.get("/v1/spaces/lab/context", params=params)
    assert response.status_code == 200, response.text
    return dict(response.json())


def test_filters_by_action_and_state(api: Api) -> None:
    api.space()
    blocked = principle(
        api, "Do not insert into a blocked slot.", 0.9, when={"key": "blocked_by", "op": "nonempty"}
    )
    anywhere = principle(api, "Inserting is risky.", 0.7)
    lifting = principle(api, "Lift with both hands.", 0.8, actions=["pick"], type="PREFER")
    ids = lambda c: [p["id"] for p in c["principles"]]  # noqa: E731
    assert set(ids(context(api))) == {blocked, anywhere, lifting}
    assert ids(context(api, action_type="insert", state={"blocked_by": ["red"]})) == [
        blocked,
        anywhere,
    ]
    assert ids(context(api, action_type="insert", state={"blocked_by": []})) == [anywhere]
    assert ids(context(api, action_type="insert", state={})) == [anywhere]
    assert ids(context(api, action_type="pick")) == [lifting]


def test_ranks_by_confidence_times_importance_and_cuts_at_k(api: Api) -> None:
    api.space()
    low = principle(api, "Rule low.", 0.6, when={"key": "a", "op": "exists"})
    high = principle(api, "Rule high.", 0.95, when={"key": "b", "op": "exists"})
    faded = principle(api, "Rule faded.", 0.99, importance=0.3, when={"key": "c", "op": "exists"})
    served = context(api)
    assert [p["id"] for p in served["principles"]] == [high, low, faded]
    assert served["principles"][0]["score"] == 0.95
    assert [p["id"] for p in context(api, k=1)["principles"]] == [high]


def test_retired_and_refuted_are_never_served(api: Api) -> None:
    api.space()
    kept = principle(api, "Kept.", 0.9, when={"key": "a", "op": "exists"})
    gone = principle(api, "Gone.", 0.9, when={"key": "b", "op": "exists"})
    api.patch(f"/v1/spaces/lab/principles/{gone}", json={"status": "retired"})
    refuted = api.post(
        "/v1/spaces/lab/hypotheses",
        json={"type": "AVOID", "statement": "Wrong.", "status": "refuted"},
    ).json()["id"]
    served = context(api)
    assert [p["id"] for p in served["principles"]] == [kept]
    assert refuted not in [h["id"] for h in served["hypotheses"]]


def test_prompt_block_marks_hypotheses_and_estimates_tokens(api: Api) -> None:
    api.space()
    principle(api, "Do not insert into a blocked slot.", 0.95)
    api.post(
        "/v1/spaces/lab/hypotheses",
        json={
            "type": "SEQUENCE",
            "statement": "Remove the blocker before inserting.",
            "actions": ["insert"],
        },
    )
    served = context(api, action_type="insert")
    assert served["prompt_block"] == (
        "## Learned Principles (Apply these!)\n\n"
        "1. [95%] [AVOID] Do not insert into a blocked slot.\n\n"
        "## Hypotheses (Consider but verify)\n\n"
        "1. [TESTING] Remove the blocker before inserting.\n"
    )
    assert served["hypotheses"][0]["tier"] == "hypothesis"
    assert served["token_estimate"] == -(-len(served["prompt_block"]) // 4)


def test_query_text_ranks_related_statements_first(api: Api) -> None:
    api.space()
    principle(api, "Tall towers of stones topple over.", 0.9, when={"key": "a", "op": "exists"})
    wanted = principle(
        api, "Rough friction surfaces grip the ball.", 0.85, when={"key": "b", "op": "exists"}
    )
    ranked = context(api, q="ball friction on rough surface")
    assert ranked["principles"][0]["id"] == wanted


def test_bad_state_is_422(api: Api) -> None:
    api.space()
    for state in ("{not json", "[1, 2]"):
        response = api.get("/v1/spaces/lab/context", params={"state": state})
        assert response.status_code == 422
        assert "state" in response.json()["detail"]
    assert api.get("/v1/spaces/lab/context", params={"k": 99}).status_code == 422
    assert api.get("/v1/spaces/none/context").status_code == 404


def served_types(api: Api, state: dict[str, Any]) -> list[str]:
    """The types of the rules a place in ``state`` is served in the space "stack"."""
    params = {"action_type": "place", "state": json.dumps(state)}
    answer = api.get("/v1/spaces/stack/context", params=params).json()
    return [r["type"] for r in (*answer["principles"], *answer["hypotheses"])]


def up_to_layer_2(support: int) -> dict[str, Any]:
    """A PREFER principle for places up to layer 2, with ``support`` observations."""
    return {
        "type": "PREFER",
        "statement": "Place boxes up to layer 2.",
        "actions": ["place"],
        "when": {"key": "layer", "op": "le", "value": 2},
        "confidence": 0.9,
        "support": support,
    }


def test_rules_that_contradict_each_other_are_not_served_side_by_side(api: Api) -> None:
    api.space("stack")
    prefer = up_to_layer_2(support=30)
    avoid = {
        "type": "AVOID",
        "statement": "Do not place heavy boxes from layer 2 up.",
        "actions": ["place"],
        "when": {
            "all": [
                {"key": "weight", "op": "eq", "value": "heavy"},
                {"key": "layer", "op": "ge", "value": 2},
            ]
        },
    }
    assert api.post("/v1/spaces/stack/principles", json=prefer).status_code == 201
    assert api.post("/v1/spaces/stack/hypotheses", json=avoid).status_code == 201

    # Both speak of a heavy box on layer 2: the principle, with the stronger evidence, wins.
    assert served_types(api, {"weight": "heavy", "layer": 2}) == ["PREFER"]
    assert served_types(api, {"weight": "heavy", "layer": 3}) == ["AVOID"]
    assert served_types(api, {"weight": "light", "layer": 1}) == ["PREFER"]


def test_a_narrower_principle_is_the_exception_to_a_broad_opposite_one(api: Api) -> None:
    """The broad rule has far more support, but its record is mostly about other states: in
    the states the narrow principle speaks of, the narrow one's record is the evidence."""
    api.space("stack")
    prefer = up_to_layer_2(support=60)
    avoid = {
        "type": "AVOID",
        "statement": "Do not place a heavy box on the paint layer.",
        "actions": ["place"],
        "when": {
            "all": [
                {"key": "weight", "op": "eq", "value": "heavy"},
                {"key": "layer", "op": "le", "value": 2},
                {"key": "surface", "op": "eq", "value": "paint"},
            ]
        },
        "confidence": 0.9,
        "support": 6,
    }
    for rule in (prefer, avoid):
        assert api.post("/v1/spaces/stack/principles", json=rule).status_code == 201

    assert served_types(api, {"weight": "heavy", "layer": 1, "surface": "paint"}) == ["AVOID"]
    assert served_types(api, {"weight": "heavy", "layer": 1, "surface": "wood"}) == ["PREFER"]
    assert served_types(api, {"weight": "light", "layer": 2, "surface": "paint"}) == ["PREFER"]


def test_query_scores_are_the_hashing_similarity_of_the_statements(api: Api) -> None:
    """Statement vectors are kept per revision of the rules; the scores are what embedding
    the statements afresh for each read gives."""
    api.space(principles_in_prompt=20)
    statements = [
        "Tall towers of stones topple over.",
        "Rough friction surfaces grip the ball.",
        "Do not insert a brick into a blocked slot.",
        "Insert the blue brick after the green one.",
        "A ball on a rough surface rolls slowly.",
        "Reorient a lying brick before inserting it.",
    ]
    for n, statement in enumerate(statements):
        principle(api, statement, 0.9 - n / 50, when={"key": f"k{n}", "op": "exists"})

    def check(q: str) -> None:
        served = context(api, q=q, action_type="insert")["principles"]
        assert len(served) == len(statements)
        similarity = hashing.similarity(q, [p["statement"] for p in served])
        for rule, sim in zip(served, similarity, strict=True):
            expected = score(0.25 + 0.75 * float(sim), rule["confidence"], rule["importance"], ())
            assert rule["score"] == round(expected, 6)
        assert served == sorted(served, key=lambda p: (-p["score"], p["id"]))

    for q in ("ball friction on rough surface", "insert the blue brick", "ball friction"):
        check(q)
        check(q)  # from the kept vectors
    statements.append("Rough balls grip on friction surfaces.")
    principle(api, statements[-1], 0.5, when={"key": "k", "op": "exists"})  # a new revision
    check("ball friction on rough surface")
