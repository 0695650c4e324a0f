from __future__ import annotations

import subprocess
import sys

import numpy as np

from service.embedding.hashing import embed_states, state_tokens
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
