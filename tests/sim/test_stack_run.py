"""The stacking task end to end: run_cell against a real service with and without memory,
the bench command, and the prior planner's no-memory calibration band."""

from __future__ import annotations

import itertools
import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from physmem_client import MemoryClient

from sim_harness.cli import main
from sim_harness.local_service import local_service
from sim_harness.runner import Cell, run_cell


@pytest.fixture(scope="module")
def service() -> Iterator[tuple[str, str]]:
    with local_service() as running:
        yield running


def test_none_and_physmem_run_and_record_scored_episodes(service: tuple[str, str]) -> None:
    url, key = service
    results = {
        condition: run_cell(Cell("seen", condition, 4, 7, url, key, task="stack", trace=True))
        for condition in ("none", "physmem")
    }
    for result in results.values():
        assert result["task"] == "stack"
        assert len(result["curve"]) == 4
        for episode in result["curve"]:
            trace = episode["trace"]
            assert len(trace) == episode["steps"]
            assert sum(step["step_score"] for step in trace) == episode["score"]
            assert trace[0]["state"]["layer"] == 1
            for before, after in itertools.pairwise(trace):
                # The tower grows by a stone that stayed up; a stone that fell alone is retried.
                grew = before["fail_tag"] is None
                assert after["state"]["layer"] == before["state"]["layer"] + grew
            assert len(trace) <= 8
            last = trace[-1]
            assert episode["success"] == (last["state"]["layer"] == 5 and last["fail_tag"] is None)
    physmem = results["physmem"]
    assert physmem["context_reads_per_episode"] > 0
    space = Cell("seen", "physmem", 4, 7, url, key, task="stack").space + "-physmem"
    client = MemoryClient(url, key, space)
    try:
        stored = client.experiences(limit=100)
        task = client.get_space().task
    finally:
        client.close()
    assert len(stored) == sum(e["steps"] for e in physmem["curve"])
    state = stored[0].symbolic_state
    assert state["action_type"] == "stack"
    assert {"surface", "shape", "size", "orientation", "layer", "support_shape"} <= set(state)
    assert isinstance(state["offset_mm"], int)
    assert task["name"] == "balanced-stacking"


def test_the_no_memory_prior_stays_in_its_calibration_band() -> None:
    # No memory needs no service; the band is the README's (the paper: 6.7, 4 in 10).
    result = run_cell(Cell("seen", "none", 60, 11, "http://unused", "unused", task="stack"))
    assert 4.5 <= result["mean_score"] <= 9.0
    assert 0.15 <= result["success_rate"] <= 0.5


def test_bench_writes_stack_results_per_seed_and_a_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "stack.json"
    code = main(
        ["bench", "--task", "stack", "--episodes", "2", "--conditions", "none",
         "--difficulty", "seen,unseen", "--workers", "1", "--out", str(out), "--no-progress"]
    )  # fmt: skip
    assert code == 0
    results = json.loads(out.read_text())["results"]
    assert [(r["difficulty"], r["condition"]) for r in results] == [
        ("seen", "none"), ("unseen", "none")
    ]  # fmt: skip
    assert "| unseen | No Memory | 1 |" in capsys.readouterr().out
    assert (tmp_path / "stack-learning.png").read_bytes()[:4] == b"\x89PNG"


def test_the_openai_planner_answers_from_the_listed_placements(tmp_path: Path) -> None:
    from sim_harness.runner import episode_seed
    from sim_harness.stack.env import make_episode
    from sim_harness.stack.menu import action_text
    from tests.chat_server import Answer, chat_server

    base = action_text(make_episode(episode_seed(1, 0)).stones[0], 0)
    out = tmp_path / "chat.json"
    with chat_server() as chat:
        chat.script(Answer(text=json.dumps({"action": base})))
        code = main(
            ["bench", "--task", "stack", "--episodes", "1", "--conditions", "physmem",
             "--planner", "openai", "--openai-base-url", chat.base_url, "--openai-model", "m",
             "--workers", "1", "--out", str(out), "--no-progress"]
        )  # fmt: skip
        prompts = chat.user_texts()
    assert code == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["planner"] == "openai"
    assert "Stack all five balance stones" in prompts[0]
    assert f"- {base}: " in prompts[0]  # the placements it may choose from
    assert result["curve"][0]["steps"] >= 1
