from __future__ import annotations

import json
import random
import subprocess
import sys

import numpy as np
import pytest

from service.embedding.hashing import embed_states, state_tokens
from service.loop import clustering
from service.loop.clustering import cluster


def test_states_become_canonical_tokens() -> None:
    tokens = state_tokens({"b": ["Red", 2], "a": True, "c": {"x": 0.5}, "d": []})
    assert tokens == "a=true b:nonempty b[]=red b[]=2 c.x=0.5 d:empty"


def test_hash_embedding_is_stable_across_processes() -> None:
    code = (
        "from service.embedding.hashing import embed_states;"
        "v = embed_states([{'a': 'x', 'b': [1]}]); print(int(v.nonzero()[1].sum()))"
    )
    runs = {
        subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            env={"PYTHONHASHSEED": seed},
        ).stdout
        for seed in ("1", "2")
    }
    assert len(runs) == 1


def test_similar_states_cluster_and_different_ones_do_not() -> None:
    states = [{"action": "insert", "blocked": True, "colour": "red"}] * 3 + [
        {"action": "insert", "blocked": True, "colour": "blue"},
        {"action": "pick", "holding": "none", "lying": True, "arm": "left"},
    ]
    groups = cluster(embed_states(states), similarity=0.6)
    assert groups[0] == [0, 1, 2, 3]
    assert [4] in groups


def test_empty_and_single_inputs() -> None:
    assert cluster(np.zeros((0, 8), dtype=np.float32), 0.6) == []
    assert cluster(embed_states([{}, {}]), 0.6) == [[0, 1]]


def _families(n: int, seed: int) -> tuple[list[dict[str, object]], list[int]]:
    """States of three kinds, each with a float reading that makes nearly every state distinct."""
    rng = random.Random(seed)
    states, kinds = [], []
    for _ in range(n):
        kind = rng.randrange(3)
        base: dict[str, object] = [
            {"action_type": "insert", "blocked": True, "colour": "red", "lying": False},
            {"action_type": "pick", "holding": "none", "arm": "left", "lying": True},
            {"action_type": "reorient", "held": "beam", "facing": "up", "stuck": True},
        ][kind]
        states.append({**base, "reading": round(rng.random(), 4)})
        kinds.append(kind)
    return states, kinds


def _partition(groups: list[list[int]]) -> set[frozenset[int]]:
    return {frozenset(g) for g in groups}


def test_past_the_linkage_bound_the_clusters_are_those_of_the_exact_tree(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    states, _ = _families(400, seed=1)
    vectors = embed_states(states)
    exact = cluster(vectors, similarity=0.6)
    monkeypatch.setattr(clustering, "LINKAGE_ROWS", 60)
    bounded = cluster(vectors, similarity=0.6)
    assert _partition(bounded) == _partition(exact)
    assert len(exact) == 3


def test_many_distinct_states_cluster_by_kind_within_bounded_work() -> None:
    states, kinds = _families(4 * clustering.LINKAGE_ROWS, seed=2)
    groups = cluster(embed_states(states), similarity=0.6)
    assert len(groups) == 3
    assert all(len({kinds[i] for i in group}) == 1 for group in groups)
    assert sorted(len(g) for g in groups) == sorted(kinds.count(k) for k in range(3))


def test_rows_far_from_every_tree_cluster_still_cluster_among_themselves(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(clustering, "LINKAGE_ROWS", 5)  # the tree holds only common states
    common = [{"kind": "common", "n": i % 5} for i in range(30)]  # frequent: the tree's rows
    rare = [{"kind": "rare", "x": i, "shared": "yes"} for i in range(12)]  # one of each
    groups = cluster(embed_states(common + rare), similarity=0.3)
    assert frozenset(range(30, 42)) in _partition(groups)


def _canonical(state: dict[str, object]) -> str:
    return json.dumps(state, sort_keys=True)


def test_kept_similarities_are_bit_for_bit_those_computed_afresh() -> None:
    """Cycle after cycle the pool grows and loses states (folded, collected); the distances
    from kept similarities equal those computed over the whole pool each time, and so do
    the clusters, through a reset past the capacity."""
    rng = random.Random(4)
    colours = ["red", "green", "blue", "gray", "pink", "orange", "black"]
    states: list[dict[str, object]] = [{"action_type": "insert"}, {}]  # one with no features
    for _ in range(560):  # lists of several lengths: unit vectors with many different norms
        states.append(
            {
                "action_type": rng.choice(["pick", "insert", "reorient"]),
                "blocked": rng.sample(colours, rng.randrange(3)),
                "remaining": rng.sample(colours, rng.randrange(1, 7)),
                "lying": rng.random() < 0.3,
                "progress": round(rng.random(), 2),
            }
        )
    kept = clustering.Similarities(capacity=450)
    resets = 0
    for low, high in ((0, 2), (0, 40), (0, 41), (0, 150), (0, 300), (0, 450), (300, 562)):
        pool = sorted(rng.sample(range(low, high), max(2, (high - low) * 4 // 5)))
        keys = [_canonical(states[i]) for i in pool]
        vectors = embed_states([states[i] for i in pool])
        before = len(kept)
        found = kept.distances(keys, vectors)
        resets += len(kept) < before
        assert found is not None
        assert np.array_equal(found, clustering.cosine_distances(vectors))
        assert cluster(vectors, 0.6, None, keys, kept) == cluster(vectors, 0.6)
    assert resets >= 1
    more, _ = _families(700, seed=6)
    assert kept.distances([_canonical(s) for s in more], embed_states(more)) is None


def test_kept_similarities_leave_dense_vectors_to_the_direct_product() -> None:
    dense = np.random.default_rng(5).random((20, 16)).astype(np.float32)
    kept = clustering.Similarities()
    assert kept.distances([str(i) for i in range(20)], dense) is None
    keys = [str(i) for i in range(20)]
    assert cluster(dense, 0.6, None, keys, kept) == cluster(dense, 0.6)
