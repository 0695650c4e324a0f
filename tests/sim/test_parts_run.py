"""The parts task end to end: run_cell against a real service with and without memory, the
bench command, and the prior planner's no-memory calibration band."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from physmem_client import MemoryClient

from sim_harness.cli import main
from sim_harness.local_service import local_service
from sim_harness.parts.shapes import ORDER
from sim_harness.runner import Cell, run_cell


@pytest.fixture(scope="module")
def service() -> Iterator[tuple[str, str]]:
    with local_service() as running:
        yield running


def test_none_and_physmem_run_and_record_scored_episodes(service: tuple[str, str]) -> None:
    url, key = service
    results = {
        condition: run_cell(Cell("standard", condition, 3, 7, url, key, task="parts", trace=True))
        for condition in ("none", "physmem")
    }
    for result in results.values():
        assert result["task"] == "parts"
        assert len(result["curve"]) == 3
        for episode in result["curve"]:
            trace = episode["trace"]
            assert len(trace) == episode["steps"]
            assert sum(step["step_score"] for step in trace) == pytest.approx(episode["score"])
            placed = sum(1 for step in trace if step["fail_tag"] is None)
            assert placed <= len(ORDER)
            assert all(step["state"]["action_type"] == "place" for step in trace)
    physmem = results["physmem"]
    assert physmem["context_reads_per_episode"] > 0
    space = Cell("standard", "physmem", 3, 7, url, key, task="parts").space + "-physmem"
    client = MemoryClient(url, key, space)
    try:
        stored = client.experiences(limit=100)
        task = client.get_space().task
    finally:
        client.close()
    assert len(stored) == sum(e["steps"] for e in physmem["curve"])
    assert {e.symbolic_state["part"] for e in stored} <= set(ORDER)
    state = stored[0].symbolic_state
    assert {"rotation", "shared_cells", "neighbour_height", "in_window"} <= set(state)
    assert not any("profile" in k or "level" in k for k in state)  # the heights are hidden
    kept = [e for e in stored if e.outcome["success"]]
    assert all(e.action["args"]["rotation"] in (0, 90, 180, 270) for e in kept)
    assert task["name"] == "parts-organization"


def test_the_no_memory_prior_stays_in_its_calibration_band() -> None:
    # No memory needs no service; the band is the README's (the paper: near 0, flat).
    result = run_cell(Cell("standard", "none", 40, 11, "http://unused", "unused", task="parts"))
    assert -2.5 <= result["mean_score"] <= 1.5
    assert result["success_rate"] <= 0.1


def test_bench_writes_parts_results_and_a_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "parts.json"
    code = main(
        ["bench", "--task", "parts", "--difficulty", "standard,ood", "--episodes", "2",
         "--conditions", "none", "--workers", "1", "--out", str(out), "--no-progress"]
    )  # fmt: skip
    assert code == 0
    results = json.loads(out.read_text())["results"]
    assert [r["difficulty"] for r in results] == ["standard", "ood"]
    assert "| ood | No Memory | 1 |" in capsys.readouterr().out
    assert (tmp_path / "parts-learning.png").read_bytes()[:4] == b"\x89PNG"
