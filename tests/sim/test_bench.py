"""`physmem-sim bench` end to end: its own service, every memory condition, results, plots."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from sim_harness.cli import main
from sim_harness.local_service import local_service
from sim_harness.memory import CONDITIONS
from sim_harness.runner import Cell, EpisodeResult, _drift_report, run_cell
from tests.chat_server import Answer, chat_server


def test_every_condition_runs_and_writes_results_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results.json"
    code = main(
        [
            "bench", "--task", "brick", "--difficulty", "easy", "--episodes", "6",
            "--conditions", ",".join(CONDITIONS), "--seed", "3", "--workers", "2",
            "--out", str(out), "--no-progress",
        ]
    )  # fmt: skip
    assert code == 0
    results = json.loads(out.read_text())["results"]
    assert [r["condition"] for r in results] == list(CONDITIONS)
    for result in results:
        assert {"task", "difficulty", "condition", "planner", "executor", "episodes",
                "success_rate", "token_ratio"} <= set(result)  # fmt: skip
        assert result["episodes"] == 6
        assert len(result["curve"]) == 6
    full = next(r for r in results if r["condition"] == "physmem")
    assert full["token_ratio"] == 1.0
    assert next(r for r in results if r["condition"] == "none")["memory_tokens"] == 0
    printed = capsys.readouterr().out
    assert "| PhysMem (full) |" in printed
    assert "(89%)" in printed  # the paper's figure beside ours
    for name in ("learning", "ablations", "resonance", "scaling"):
        png = tmp_path / f"results-{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_same_seed_gives_the_same_results(tmp_path: Path) -> None:
    curves = []
    for run in range(2):
        out = tmp_path / f"r{run}.json"
        main(["bench", "--difficulty", "medium", "--episodes", "8", "--conditions",
              "none,physmem", "--seed", "5", "--out", str(out), "--no-progress"])  # fmt: skip
        results = json.loads(out.read_text())["results"]
        curves.append([[e["success"], e["steps"], e["principles"]] for r in results
                       for e in r["curve"]])  # fmt: skip
    assert curves[0] == curves[1]


def test_drift_is_reported_and_stale_principles_are_counted() -> None:
    with local_service() as (url, key):
        result = run_cell(Cell("medium", "oracle-rules", 24, 2, url, key, drift_at=12))
    drift = result["drift"]
    assert drift["drift_at"] == 12
    # The laws that lying bricks do not fit and upright ones do turn false at the drift; a
    # fixed memory keeps serving them.
    assert drift["stale_principles_at_drift"] == 2
    assert drift["episodes_reached_by_a_stale_principle"] >= 6
    assert drift["episodes_until_stale_unserved"] is None
    # Fixed rules are never demoted: they stay principles as long as they are served.
    assert drift["episodes_until_no_stale_principle"] is None


def _after_drift(
    index: int,
    served: int,
    as_principles: int,
    contradictions: int,
    through_principle: int | None = None,
) -> Any:
    """An episode after the drift; unless told, a stale rule reached its last decision."""
    return EpisodeResult(index, False, 10, None, 1, 0, 0.0, 0.0, True, served, {}, 0,
                         contradictions, as_principles,
                         contradictions if through_principle is None else through_principle,
                         contradictions if served else 0)  # fmt: skip


def test_a_demoted_stale_rule_counts_until_it_stops_being_a_principle() -> None:
    before = [EpisodeResult(i, True, 10, None, 1, 0, 0.0, 0.0, False, 0) for i in range(20)]
    # Served as a principle for two episodes (3 contradictions), then as a hypothesis for four.
    after = [
        _after_drift(20, 1, 1, 2),
        _after_drift(21, 1, 1, 1),
        *(_after_drift(22 + i, 1, 0, 2) for i in range(4)),
        *(_after_drift(26 + i, 0, 0, 0) for i in range(14)),
    ]
    drift = _drift_report([*before, *after], 20, 1)
    assert drift["episodes_until_no_stale_principle"] == 2
    assert drift["contradictions_until_no_stale_principle"] == 3
    assert drift["episodes_until_stale_unserved"] == 6
    assert drift["contradictions_until_stale_unserved"] == 11


def test_contradictions_stop_counting_at_the_last_decision_a_stale_principle_reached() -> None:
    before = [EpisodeResult(i, True, 10, None, 1, 0, 0.0, 0.0, False, 0) for i in range(20)]
    # Demoted in the first drifted episode after its third contradiction; six more follow in
    # that episode with the rule a hypothesis, which are not the principle's to answer for.
    after = [
        _after_drift(20, 1, 1, 9, through_principle=3),
        *(_after_drift(21 + i, 0, 0, 0) for i in range(19)),
    ]
    drift = _drift_report([*before, *after], 20, 1)
    assert drift["episodes_until_no_stale_principle"] == 1
    assert drift["contradictions_until_no_stale_principle"] == 3
    assert drift["contradictions_through_last_stale_principle_episode"] == 9
    assert drift["contradictions_until_stale_unserved"] == 9


def test_the_openai_planner_through_a_chat_completions_server(tmp_path: Path) -> None:
    out = tmp_path / "chat.json"
    with chat_server() as chat:
        # A model that first rambles, then answers as asked.
        chat.script(Answer(text="I would like to think first."), Answer(text='{"action": "done"}'))
        code = main(
            ["bench", "--difficulty", "easy", "--episodes", "2", "--conditions", "physmem",
             "--planner", "openai", "--openai-base-url", chat.base_url, "--openai-model", "m",
             "--out", str(out), "--no-progress"]
        )  # fmt: skip
        prompts = chat.user_texts()
    assert code == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["planner"] == "openai"
    assert result["episodes"] == 2
    first = prompts[0]
    for section in ("## Task", "## Actions", "## Current state", "## Long-term memory"):
        assert section in first
    assert "In the hand: nothing." in first
    assert any("Answer with exactly one of" in p for p in prompts)  # the correction was sent


def test_each_stale_principle_answers_for_its_own_contradictions() -> None:
    before = [EpisodeResult(i, True, 10, None, 1, 0, 0.0, 0.0, False, 0) for i in range(20)]
    first = _after_drift(20, 2, 2, 9, through_principle=7)
    second = _after_drift(21, 1, 1, 2)
    # "a" was demoted after its third contradiction and met one more; "b" was not served
    # as a principle in the first episode, and was dropped at the end of the second.
    first.stale_rules = {"a": [4, 3], "b": [5, -1]}
    second.stale_rules = {"b": [2, 2]}
    rest = [_after_drift(22 + i, 0, 0, 0) for i in range(18)]
    drift = _drift_report([*before, first, second, *rest], 20, 2)
    assert drift["contradictions_per_stale_principle"] == {"a": 3, "b": 7}
