"""The service applies the shared rule-language vectors exactly as the evaluator does: a
principle is served for a state if and only if its predicate holds there."""

from __future__ import annotations

import json
from pathlib import Path

from tests.conftest import Api

VECTORS = json.loads((Path(__file__).parents[1] / "data" / "predicates.json").read_text())


def test_context_serves_exactly_the_rules_whose_predicate_holds(api: Api) -> None:
    api.space()
    expected: dict[str, bool] = {}
    for n, case in enumerate(VECTORS["valid"]):
        rule = {
            "type": "AVOID",
            "statement": f"Vector {n}: {case['name']}",
            "when": case["when"],
            "actions": [f"a{n}"],
        }
        response = api.post("/v1/spaces/lab/principles", json=rule)
        assert response.status_code in (201, 409), response.text
        if response.status_code == 201:
            expected[response.json()["id"]] = case["expect"]
    state = json.dumps(VECTORS["state"])
    for rule_id, holds in expected.items():
        action = api.get(f"/v1/spaces/lab/principles/{rule_id}").json()["actions"][0]
        served = api.get(
            "/v1/spaces/lab/context", params={"action_type": action, "state": state}
        ).json()["principles"]
        assert ([p["id"] for p in served] == [rule_id]) is holds, rule_id


def test_invalid_vectors_are_refused_with_their_path(api: Api) -> None:
    api.space()
    for case in VECTORS["invalid"]:
        response = api.post(
            "/v1/spaces/lab/principles",
            json={"type": "AVOID", "statement": "x", "when": case["when"]},
        )
        assert response.status_code == 422, case["name"]
        assert case["path"] in response.text, (case["name"], response.text)
