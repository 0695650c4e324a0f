"""The ``minilm`` embedder (the semantic extra), and the fallback when it is missing."""

from __future__ import annotations

import logging
import os

import numpy as np
import pytest

from service.embedding import embedder_for, minilm
from tests.conftest import Api, experience

if not minilm.available() and not os.environ.get("CI"):
    pytest.skip("the semantic extra is not installed", allow_module_level=True)


@pytest.fixture(autouse=True)
def _fresh_registry() -> None:
    embedder_for.cache_clear()


def test_states_embed_offline_into_unit_vectors() -> None:
    model = embedder_for("minilm")
    assert model.name == "minilm"
    blocked = {"action_type": "insert", "blocked_by": ["green"], "progress": 0.5}
    similar = {"action_type": "insert", "blocked_by": ["blue"], "progress": 0.5}
    other = {"action_type": "reorient", "holding": "nail", "lying": True}
    vectors = model.states([blocked, similar, other])
    assert vectors.shape == (3, minilm.DIMENSIONS)
    assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-4)
    assert vectors[0] @ vectors[1] > vectors[0] @ vectors[2]
    assert os.environ["HF_HUB_OFFLINE"] == "1"


def test_ranking_understands_words_the_hashing_embedder_does_not() -> None:
    statements = [
        "Reorient a lying nail before inserting it.",
        "Do not insert a brick while another one obstructs its hole.",
    ]
    query = "the slot is blocked"
    semantic = embedder_for("minilm").similarity(query, statements)
    assert semantic[1] > semantic[0]
    hashed = embedder_for("hashing").similarity(query, statements)
    assert hashed[1] == pytest.approx(0.0)  # no word in common


def test_without_the_extra_minilm_falls_back_to_hashing(
    monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setattr(minilm, "available", lambda: False)
    with caplog.at_level(logging.WARNING, logger="physmem.embedding"):
        assert embedder_for("minilm").name == "hashing"
    assert "semantic extra" in caplog.text


def test_a_minilm_space_embeds_each_experience_once_and_learns(api: Api) -> None:
    api.space(embedder="minilm")
    items = []
    for n in range(24):
        blocked = n % 2 == 0
        state = {"action_type": "insert", "blocked_by": ["green"] if blocked else []}
        items.append(experience(n, success=not blocked, state=state))
    assert api.post("/v1/spaces/lab/experiences", json={"experiences": items}).status_code == 201
    first = api.post("/v1/spaces/lab/consolidate").json()
    assert first["details"]["embedded"] == 2  # two distinct states, embedded once each
    hypotheses = api.get("/v1/spaces/lab/hypotheses").json()["items"]
    assert {"key": "blocked_by", "op": "nonempty"} in [h["when"] for h in hypotheses]
    more = [experience(100 + n, state=items[n]["symbolic_state"]) for n in range(4)]
    assert api.post("/v1/spaces/lab/experiences", json={"experiences": more}).status_code == 201
    second = api.post("/v1/spaces/lab/consolidate").json()
    assert second["details"]["embedded"] == 0  # the stored vectors were reused
    context = api.get("/v1/spaces/lab/context", params={"q": "the hole is obstructed"})
    assert context.status_code == 200
