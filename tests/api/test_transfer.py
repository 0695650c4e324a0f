"""Export and import: prior knowledge moves between spaces; bulk import stays fast."""

from __future__ import annotations

from tests.conftest import Api


def test_export_is_import_input(api: Api) -> None:
    api.space("src")
    api.space("dst")
    rules = [
        {
            "type": "AVOID",
            "statement": "No insert when blocked.",
            "actions": ["insert"],
            "when": {"key": "blocked_by", "op": "nonempty"},
            "confidence": 0.92,
            "support": 7,
            "contradict": 1,
        },
        {
            "type": "PREFER",
            "statement": "Reorient lying bricks first.",
            "actions": ["reorient"],
            "when": {"key": "lying", "op": "eq", "value": True},
            "pinned": True,
        },
    ]
    for rule in rules:
        assert api.post("/v1/spaces/src/principles", json=rule).status_code == 201
    api.post("/v1/spaces/src/hypotheses", json={"type": "GENERAL", "statement": "Maybe."})
    exported = api.get("/v1/spaces/src/export").json()
    assert exported["space"] == "src"
    assert len(exported["principles"]) == 2
    assert len(exported["hypotheses"]) == 1
    imported = api.post("/v1/spaces/dst/import", json=exported).json()
    assert (imported["principles"], imported["hypotheses"], imported["skipped"]) == (2, 1, 0)
    again = api.post("/v1/spaces/dst/import", json=exported).json()
    assert (again["principles"], again["skipped"]) == (0, 3)
    copied = api.get("/v1/spaces/dst/principles").json()["items"]
    by_statement = {r["statement"]: r for r in copied}
    first = by_statement["No insert when blocked."]
    assert (first["confidence"], first["support"], first["contradict"]) == (0.92, 7, 1)
    assert first["source"] == "import"
    assert by_statement["Reorient lying bricks first."]["pinned"]
    history = api.get(f"/v1/spaces/dst/principles/{first['id']}/history").json()["items"]
    assert [h["change"] for h in history] == ["import"]


def test_import_validates_each_item(api: Api) -> None:
    api.space()
    bad = {
        "principles": [
            {"type": "AVOID", "statement": "ok"},
            {"type": "AVOID", "statement": "bad", "when": {"key": "x", "op": "nope"}},
        ]
    }
    response = api.post("/v1/spaces/lab/import", json=bad)
    assert response.status_code == 422
    assert "principles" in response.text
    wrong_tier = {"hypotheses": [{"type": "AVOID", "statement": "x", "status": "active"}]}
    response = api.post("/v1/spaces/lab/import", json=wrong_tier)
    assert response.status_code == 422
    assert "hypotheses[0].status" in response.text
    assert api.get("/v1/spaces/lab/principles").json()["items"] == []


def test_ten_thousand_rules_in_four_calls(api: Api) -> None:
    api.space()
    total = 0
    for call in range(4):
        items = [
            {
                "type": "AVOID",
                "statement": f"Rule {call}-{n}",
                "actions": ["insert"],
                "when": {"key": "slot", "op": "eq", "value": call * 2500 + n},
            }
            for n in range(2500)
        ]
        response = api.post("/v1/spaces/lab/import", json={"principles": items})
        assert response.status_code == 200, response.text[:300]
        total += response.json()["principles"]
    assert total == 10_000
    stats = api.get("/v1/spaces/lab/stats").json()
    assert stats["tiers"]["principles_active"] == 10_000
    served = api.get(
        "/v1/spaces/lab/context", params={"action_type": "insert", "state": '{"slot": 7777}'}
    ).json()
    assert [p["statement"] for p in served["principles"]] == ["Rule 3-277"]


def test_import_over_the_cap_is_refused(api: Api) -> None:
    api.space()
    items = [{"type": "GENERAL", "statement": f"r{n}"} for n in range(5001)]
    response = api.post("/v1/spaces/lab/import", json={"hypotheses": items})
    assert response.status_code in (413, 422)
    assert api.get("/v1/spaces/lab/hypotheses").json()["items"] == []


def test_a_full_export_restores_every_rule_and_history_row(api: Api) -> None:
    from tests.synthetic import World, play

    api.space("src")
    world = World(seed=3)
    for episode in range(10):
        play(api, "src", world, episode)
    pid = api.post(
        "/v1/spaces/src/principles",
        json={"type": "AVOID", "statement": "Operator rule.", "actions": ["pick"]},
    ).json()["id"]
    api.patch(f"/v1/spaces/src/principles/{pid}", json={"confidence": 0.6})
    gone = api.post(
        "/v1/spaces/src/hypotheses", json={"type": "GENERAL", "statement": "Short-lived."}
    ).json()["id"]
    api.delete(f"/v1/spaces/src/hypotheses/{gone}")
    backup = api.get("/v1/spaces/src/export", params={"full": True}).json()
    api.space("dst")
    restored = api.post("/v1/spaces/dst/import", json=backup).json()
    assert restored["skipped"] == 0

    def rules(space: str) -> list[tuple[object, ...]]:
        keys = (
            "tier",
            "status",
            "type",
            "statement",
            "when",
            "confidence",
            "support",
            "contradict",
            "pinned",
            "source",
        )
        found = []
        for tier in ("principles", "hypotheses"):
            items = api.get(f"/v1/spaces/{space}/{tier}", params={"limit": 500}).json()["items"]
            found += [tuple(str(r[k]) for k in keys) for r in items]
        return sorted(found)

    assert rules("dst") == rules("src")
    assert len(rules("src")) > 3
    moved = dict(
        zip(
            [r["id"] for r in backup["principles"] + backup["hypotheses"]],
            restored["ids"],
            strict=True,
        )
    )
    again = api.get("/v1/spaces/dst/export", params={"full": True}).json()["history"]
    copies = {
        (moved.get(h["rule_id"], h["rule_id"]), h["change"], h["key_id"], h["at"]) for h in again
    }
    originals = {
        (moved.get(h["rule_id"], h["rule_id"]), h["change"], h["key_id"], h["at"])
        for h in backup["history"]
    }
    assert originals <= copies
    assert any(h["rule_id"] == gone and h["change"] == "delete" for h in backup["history"])


def test_imported_history_is_marked_and_cannot_pose_as_a_local_change(api: Api) -> None:
    api.space("lab")
    admin_key = api.post("/v1/keys", json={"role": "operator"}).json()["id"]
    local = api.post(
        "/v1/spaces/lab/principles", json={"type": "AVOID", "statement": "Local rule."}
    ).json()["id"]
    forged = {
        "change": "update",
        "key_id": admin_key,  # a key of this service
        "at": "2099-01-01T00:00:00Z",
        "before": {"confidence": 0.1},
        "after": {"confidence": 0.9},
    }
    body = {
        "principles": [
            {"id": "r-from-file", "type": "AVOID", "statement": "Imported.", "actions": ["pick"]}
        ],
        "history": [{**forged, "rule_id": "r-from-file"}, {**forged, "rule_id": local}],
    }
    assert api.post("/v1/spaces/lab/import", json=body).status_code == 200
    history = api.get("/v1/spaces/lab/principles/r-from-file/history").json()["items"]
    assert [(h["change"], h["imported"]) for h in history] == [("update", True), ("import", False)]
    assert history[0]["key_id"] == admin_key  # kept as the file said, but marked
    assert history[1]["key_id"] != admin_key  # the import itself is by the importing key
    # A file may not write the history of a rule that did not come with it.
    own = api.get(f"/v1/spaces/lab/principles/{local}/history").json()["items"]
    assert [(h["change"], h["imported"]) for h in own] == [("create", False)]
