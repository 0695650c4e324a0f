"""The loop over HTTP: hidden rules become served principles with nobody's help, and every
mechanism switch changes behaviour as the paper's ablations describe."""

from __future__ import annotations

from typing import Any

from service.repositories.spaces import SpaceRepository
from tests.conftest import Api
from tests.synthetic import (
    World,
    contradicts_blocking,
    play,
    served_principles,
    serves_blocked_rule,
    truth,
)


def test_learns_the_hidden_rules_and_no_false_one(api: Api) -> None:
    api.space("syn")
    world = World(seed=3)
    learned_at: dict[str, int] = {}
    for episode in range(45):
        play(api, "syn", world, episode)
        for rule in served_principles(api, "syn"):
            learned_at.setdefault(str(rule["when"]), episode)
    served = served_principles(api, "syn")
    whens = [p["when"] for p in served]
    assert {"key": "target_blocked_by_colors", "op": "nonempty"} in whens
    assert {"key": "lying", "op": "eq", "value": True} in whens
    assert all(truth(p) >= 0.95 for p in served), [(p["statement"], truth(p)) for p in served]
    # General, not one rule per blocker colour.
    assert not any("contains" in str(p["when"]) for p in served)
    # Both laws within 20 episodes of six steps (the old gate took up to 40).
    assert max(learned_at.values()) <= 20, learned_at
    stats = api.get("/v1/spaces/syn/stats").json()
    assert stats["tiers"]["experiences_folded"] > 0
    assert stats["reports"][-1]["trigger"] == "manual"


def test_a_rule_is_dropped_soon_after_the_world_changes(api: Api) -> None:
    api.space("syn")
    world = World(seed=5)
    for episode in range(30):
        play(api, "syn", world, episode)
    assert serves_blocked_rule(api, "syn")
    world.blocking_matters = False
    dropped_after = None
    contradictions = 0
    for episode in range(30, 60):
        items = world.episode(episode)
        contradictions += contradicts_blocking(items)
        play(api, "syn", world, episode, items=items)
        if not serves_blocked_rule(api, "syn"):
            dropped_after = episode - 29
            break
    # demote_window 5 / demote_contradictions 3: a handful of contradictions, not dozens.
    assert dropped_after is not None, "the stale principle is still served"
    assert contradictions <= 6, contradictions
    history = []
    for rule in api.get("/v1/spaces/syn/hypotheses", params={"limit": 500}).json()["items"]:
        if rule["when"] == {"key": "target_blocked_by_colors", "op": "nonempty"}:
            history = api.get(f"/v1/spaces/syn/hypotheses/{rule['id']}/history").json()["items"]
    assert "demote" in [h["change"] for h in history]
    # Back in working memory, it is not offered as a hypothesis while it keeps failing.
    context = api.get("/v1/spaces/syn/context", params={"action_type": "insert"}).json()
    assert all(
        h["when"] != {"key": "target_blocked_by_colors", "op": "nonempty"}
        for h in context["hypotheses"]
    )


def _learn(api: Api, episodes: int = 25, seed: int = 3, **config: Any) -> World:
    api.space("syn", **config)
    world = World(seed=seed)
    for episode in range(episodes):
        play(api, "syn", world, episode)
    return world


def test_without_verification_drafts_are_served_at_once(api: Api) -> None:
    api.space("syn", verification=False)
    report = play(api, "syn", World(seed=3), 0)
    for episode in range(1, 4):
        report = play(api, "syn", World(seed=3 + episode), episode)
        if report["drafted"]:
            break
    principles = served_principles(api, "syn")
    assert principles, "a draft should have gone straight to long-term memory"
    assert all(p["support"] == 0 or p["source"] == "induction" for p in principles)
    assert api.get("/v1/spaces/syn/hypotheses", params={"status": "testing"}).json()["items"] == []


def test_with_verification_every_principle_was_tested_first(api: Api) -> None:
    _learn(api)
    principles = served_principles(api, "syn")
    assert principles
    for rule in principles:
        history = api.get(f"/v1/spaces/syn/principles/{rule['id']}/history").json()["items"]
        assert [h["change"] for h in history][:2] == ["draft", "promote"]
        assert rule["support"] >= 3
        assert rule["accuracy"] >= 0.85
        assert rule["confidence"] >= 0.85  # its measured reliability


def test_without_resonance_every_cycle_drafts_from_every_cluster(api: Api) -> None:
    _learn(api, episodes=3, resonance=False)
    quiet = api.post("/v1/spaces/syn/consolidate").json()
    assert quiet["details"]["clusters_with_news"] == quiet["clusters"] > 0
    api.delete("/v1/spaces/syn")
    _learn(api, episodes=3)
    quiet = api.post("/v1/spaces/syn/consolidate").json()
    assert quiet["details"]["clusters_with_news"] == 0


def test_without_folding_experiences_stay_unfolded(api: Api) -> None:
    _learn(api, folding=False)
    assert served_principles(api, "syn")
    assert api.get("/v1/spaces/syn/stats").json()["tiers"]["experiences_folded"] == 0


def test_without_working_memory_hypotheses_are_not_served(api: Api) -> None:
    api.space("syn", working_memory=False)
    world = World(seed=3)
    testing: list[dict[str, Any]] = []
    for episode in range(15):
        play(api, "syn", world, episode)
        testing = api.get("/v1/spaces/syn/hypotheses", params={"status": "testing"}).json()
        if testing["items"]:
            break
    assert testing["items"], "no hypothesis was drafted"
    assert api.get("/v1/spaces/syn/context").json()["hypotheses"] == []


def test_without_episodic_memory_nothing_is_learned(api: Api) -> None:
    _learn(api, episodes=8, episodic=False)
    assert served_principles(api, "syn") == []
    assert api.get("/v1/spaces/syn/hypotheses").json()["items"] == []


def test_without_forgetting_principles_keep_their_importance(api: Api) -> None:
    _learn(api, episodes=25, forgetting=False)
    assert all(p["importance"] == 1.0 for p in served_principles(api, "syn"))
    api.delete("/v1/spaces/syn")
    _learn(api, episodes=25)
    assert any(p["importance"] < 1.0 for p in served_principles(api, "syn"))


def _pouring(seed: int, episode: int) -> list[dict[str, Any]]:
    """Paper cups fail with hot liquid 98% of the time; every other pour fails 5%."""
    import random

    rng = random.Random(seed * 1000 + episode)
    items = []
    for step in range(6):
        state = {
            "liquid": rng.choice(["hot", "cold", "water"]),
            "cup_material": rng.choice(["paper", "glass", "steel"]),
            "fill": rng.choice([0.25, 0.5, 0.75]),
        }
        risky = state["liquid"] == "hot" and state["cup_material"] == "paper"
        success = rng.random() >= (0.98 if risky else 0.05)
        items.append(
            {
                "client_id": f"p{episode}-{step}",
                "episode": str(episode),
                "step": step,
                "action": {"type": "pour"},
                "outcome": {"success": success},
                "symbolic_state": state,
            }
        )
    return items


def test_the_pouring_law_becomes_a_principle_within_a_short_session(api: Api) -> None:
    from physmem_client.predicates import canonical

    exact = canonical(
        {
            "all": [
                {"key": "liquid", "op": "eq", "value": "hot"},
                {"key": "cup_material", "op": "eq", "value": "paper"},
            ]
        }
    )
    learned: dict[int, int] = {}
    for seed in range(2, 6):
        space = f"pour{seed}"
        api.space(space)
        for episode in range(1, 16):
            body = {"experiences": _pouring(seed, episode)}
            assert api.post(f"/v1/spaces/{space}/experiences", json=body).is_success
            api.post(f"/v1/spaces/{space}/episodes/{episode}/end", json={"success": True})
            api.post(f"/v1/spaces/{space}/consolidate")
            principles = served_principles(api, space)
            if any(canonical(p["when"]) == exact for p in principles):
                learned[seed] = episode
                break
        for rule in principles:
            assert rule["expect"] == "failure"
            assert rule["confidence"] > 0.85
    # Within a short session (the old gate had not promoted it after 60 episodes).
    assert sorted(learned) == [2, 3, 4, 5], learned


def _rules_revision(api: Api, name: str) -> int:
    database = api.client.app.state.runtime.database  # type: ignore[attr-defined]
    with database.unit_of_work(write=False) as session:
        space = SpaceRepository(session).by_name(name)
        assert space is not None
        return int(space.rules_revision)


def test_a_cycle_that_changes_no_served_rule_keeps_the_rules_revision(api: Api) -> None:
    api.space("syn")
    world = World(seed=3)
    for episode in range(12):
        play(api, "syn", world, episode)
    assert served_principles(api, "syn")
    before = _rules_revision(api, "syn")
    # News that no rule speaks of: every rule is judged again (its watermark moves), none
    # changes in what a context read shows, so no replica needs to rebuild its snapshot.
    unrelated = {
        "episode": "12",
        "step": 0,
        "action": {"type": "wave", "text": "wave"},
        "outcome": {"success": True},
        "symbolic_state": {},
    }
    answer = api.post("/v1/spaces/syn/experiences", json={"experiences": [unrelated]})
    assert answer.status_code in (200, 201), answer.text
    report = api.post("/v1/spaces/syn/consolidate")
    assert report.status_code == 200, report.text
    assert _rules_revision(api, "syn") == before
    # Evidence about the rules moves their served counts: the revision follows.
    play(api, "syn", world, 13)
    assert _rules_revision(api, "syn") > before
