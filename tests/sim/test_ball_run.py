"""The ball task end to end: run_cell against a real service with and without memory, the
bench command, and the prior planner's no-memory calibration band."""

from __future__ import annotations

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
        condition: run_cell(Cell("soccer", condition, 4, 7, url, key, task="ball", trace=True))
        for condition in ("none", "physmem")
    }
    for result in results.values():
        assert result["task"] == "ball"
        assert result["difficulty"] == "soccer"
        assert len(result["curve"]) == 4
        assert all(isinstance(e["score"], int) for e in result["curve"])
        assert result["mean_score"] == pytest.approx(
            sum(e["score"] for e in result["curve"]) / 4, abs=1e-3
        )
        assert all(1 <= e["steps"] <= 6 for e in result["curve"])
        for episode in result["curve"]:
            trace = episode["trace"]
            assert len(trace) == episode["steps"]
            assert sum(step["step_score"] for step in trace) == episode["score"]
            assert all(step["state"]["action_type"] == "push" for step in trace)
    physmem = results["physmem"]
    assert physmem["context_reads_per_episode"] > 0
    space = Cell("soccer", "physmem", 4, 7, url, key, task="ball").space + "-physmem"
    client = MemoryClient(url, key, space)
    try:
        stored = client.experiences(limit=100)
        task = client.get_space().task
    finally:
        client.close()
    assert len(stored) == sum(e["steps"] for e in physmem["curve"])
    state = stored[0].symbolic_state
    assert state["action_type"] == "push"
    assert state["speed_mm_s"] in (150, 300, 450)
    assert {"aim_distance_mm", "distance_to_target_mm", "path_clear", "points_safe"} <= set(state)
    assert "ball" not in state  # the hidden physics are not shown
    assert task["name"] == "ball-navigation"


def test_the_brick_only_conditions_are_refused_for_ball(service: tuple[str, str]) -> None:
    with pytest.raises(ValueError, match="no condition"):
        run_cell(Cell("soccer", "oracle-rules", 1, 1, *service, task="ball"))


def test_the_no_memory_prior_stays_in_its_calibration_band() -> None:
    # No memory needs no service; the band is the README's (the paper: mean score 0.7).
    result = run_cell(Cell("soccer", "none", 60, 11, "http://unused", "unused", task="ball"))
    assert -1.0 <= result["mean_score"] <= 2.5
    assert result["success_rate"] <= 0.12


def test_bench_writes_ball_results_per_seed_and_a_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ball.json"
    code = main(
        ["bench", "--task", "ball", "--episodes", "2", "--conditions", "none,physmem",
         "--seeds", "1,2", "--workers", "1", "--out", str(out), "--no-progress"]
    )  # fmt: skip
    assert code == 0
    results = json.loads(out.read_text())["results"]
    assert [(r["condition"], r["seed"]) for r in results] == [
        ("none", 1), ("none", 2), ("physmem", 1), ("physmem", 2)
    ]  # fmt: skip
    assert "| soccer | PhysMem (full) | 2 |" in capsys.readouterr().out
    assert (tmp_path / "ball-learning.png").read_bytes()[:4] == b"\x89PNG"


def test_the_openai_planner_answers_from_the_listed_pushes(tmp_path: Path) -> None:
    from sim_harness.ball.env import make_episode
    from sim_harness.ball.menu import push_for
    from sim_harness.runner import episode_seed
    from tests.chat_server import Answer, chat_server

    first = push_for(make_episode(episode_seed(1, 0)).start, "pre_archway", "low", "short")
    out = tmp_path / "chat.json"
    with chat_server() as chat:
        chat.script(Answer(text=json.dumps({"action": first.text})))
        code = main(
            ["bench", "--task", "ball", "--episodes", "1", "--conditions", "physmem",
             "--planner", "openai", "--openai-base-url", chat.base_url, "--openai-model", "m",
             "--workers", "1", "--out", str(out), "--no-progress"]
        )  # fmt: skip
        prompts = chat.user_texts()
    assert code == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["planner"] == "openai"
    assert "## Task" in prompts[0]
    assert "Push the ball through the archway" in prompts[0]
    assert f"- {first.text}: aim pre_archway" in prompts[0]  # the pushes it may choose from
    assert result["curve"][0]["steps"] >= 1
