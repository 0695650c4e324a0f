"""The learning suite: its tasks keep their stated laws, its truth is exact, and its runner
measures what a real service learns."""

from __future__ import annotations

import argparse
import json
import statistics
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from bench.learning_suite import ROWS, Row, main, parse_rows, run_task
from bench.rule_truth import TaskTruth
from bench.synthetic_tasks import CELLS, Task, generate
from tests.conftest import ADMIN
from tests.e2e.server import Server


def _outcomes(task: Task, episodes: int = 400) -> dict[str, list[float]]:
    """Per law: how often its outcome followed under its condition, how often the action
    ended the other way outside it, and the relevant observations per episode."""
    seen: dict[str, list[float]] = {"holds": [], "outside": [], "relevant": []}
    for law, holds in zip(task.laws, task.matchers, strict=True):
        inside, followed, outside, other = 0, 0, 0, 0
        for number in range(episodes):
            for step in task.episode(number):
                if step.action != law.action:
                    continue
                expected = step.success == (law.expect == "success")
                if holds(step.state):
                    inside, followed = inside + 1, followed + expected
                else:
                    outside, other = outside + 1, other + expected
        seen["holds"].append(followed / inside)
        seen["outside"].append(other / outside)
        seen["relevant"].append(inside / episodes)
    return seen


def test_the_generator_is_seeded_balanced_and_shaped_as_stated() -> None:
    tasks = generate(32, seed=5)
    assert tasks == generate(32, seed=5)
    assert tasks[0].episode(3) == generate(1, seed=5)[0].episode(3)
    assert [t.laws for t in tasks] != [t.laws for t in generate(32, seed=6)]
    assert Counter((t.shape, t.noisy, t.dense) for t in tasks) == dict.fromkeys(CELLS, 2)
    for task in tasks:
        assert 2 <= len(task.actions) <= 3
        assert 5 <= len(task.features) <= 8
        assert 1 <= len(task.laws) <= 2
        assert len({law.action for law in task.laws}) == len(task.laws)
        kinds = {f.kind for f in task.features}
        assert {"category", "flag", "list"} <= kinds
        assert kinds & {"int", "float"}
        assert all(4 <= len(task.episode(n)) <= 8 for n in range(5))
    laws = [law for t in tasks for law in t.laws]
    assert 0.1 < sum(law.type == "PREFER" for law in laws) / len(laws) < 0.4


def test_the_laws_hold_at_their_stated_rates() -> None:
    tasks = generate(16, seed=1)
    rates: dict[tuple[bool, bool], dict[str, list[float]]] = {}
    for task in tasks:
        seen = _outcomes(task)
        cell = rates.setdefault((task.noisy, task.dense), {k: [] for k in seen})
        for name, values in seen.items():
            cell[name] += values
    for (noisy, dense), cell in rates.items():
        if noisy:
            assert statistics.fmean(cell["holds"]) == pytest.approx(0.9, abs=0.03)
            assert statistics.fmean(cell["outside"]) == pytest.approx(0.1, abs=0.03)
        else:
            assert min(cell["holds"]) == 1.0
            assert 0.01 < statistics.fmean(cell["outside"]) < 0.06
        target = 1.0 if dense else 0.25
        assert statistics.fmean(cell["relevant"]) == pytest.approx(target, rel=0.25)


def test_a_laws_own_rule_is_as_reliable_as_the_law() -> None:
    for task in generate(8, seed=2):
        truth = TaskTruth(task, samples=2000, per_law=200)
        for n, law in enumerate(task.laws):
            own = {"actions": [law.action], "expect": law.expect, "when": law.when}
            assert truth.reliability(own) == pytest.approx(law.holds)
            assert truth.coverage(own, n) == 1.0
            assert truth.captures(own, n, 0.85, 0.9) is (law.holds >= 0.85)
            opposite = {**own, "expect": "success" if law.expect == "failure" else "failure"}
            assert truth.reliability(opposite) == pytest.approx(1 - law.holds)
            # "This action always ends this way" is far from reliable: it would be false.
            always = truth.reliability({**own, "when": {}})
            assert always is not None
            assert always < 0.85
        impossible = {"key": "no_such_feature", "op": "exists"}
        assert truth.reliability({"actions": [], "expect": "failure", "when": impossible}) is None


def test_rows_are_built_in_names_or_named_configs() -> None:
    rows = parse_rows('default,old-gate,slow={"promote_support": 5, "x": [1, 2]}')
    assert rows == [
        Row("default", {}),
        Row("old-gate", ROWS["old-gate"]),
        Row("slow", {"promote_support": 5, "x": [1, 2]}),
    ]
    with pytest.raises(argparse.ArgumentTypeError, match="unknown row"):
        parse_rows("nonsense")


@pytest.fixture
def http(database_url: str, tmp_path: Path) -> Iterator[httpx.Client]:
    server = Server(database_url, tmp_path, ADMIN, {"PHYSMEM_SCHEDULER": "false"}).start()
    with httpx.Client(
        base_url=server.url, headers={"Authorization": f"Bearer {ADMIN}"}, timeout=60
    ) as client:
        yield client
    server.stop()


def test_a_clean_dense_equality_is_learned_and_measured(http: httpx.Client) -> None:
    # Task 16 of seed 0: "lift fails when wet is false", no noise, dense evidence. Today's
    # gate promotes it after about 20 relevant observations; the run leaves a few to spare.
    task = generate(17, seed=0)[16]
    assert task.cell == "eq/clean/dense"
    assert len(task.laws) == 1
    result = run_task(http, task, TaskTruth(task), Row("default", {}), 24, "suite-test")
    (law,) = result["laws"]
    assert law["learned_at"] is not None
    assert law["learned_at"] <= 24
    assert law["first_sight"] <= law["drafted_at"] <= law["learned_at"]
    assert 3 <= law["observations"] <= law["relevant"]
    assert law["held_at_end"]
    assert all(0 <= e <= 1 for e in result["principle_errors"] + result["hypothesis_errors"])
    assert result["principle_errors"]
    assert all(rule["reliability"] < 0.85 for rule in result["false_ever"])
    assert http.get("/v1/spaces/suite-test").status_code == 404


def test_the_command_writes_results_a_table_and_a_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out, png = tmp_path / "suite.json", tmp_path / "suite.png"
    argv = ["--tasks", "2", "--rows", "default,same={}", "--dense-episodes", "3"]
    argv += ["--sparse-episodes", "4", "--out", str(out), "--plot", str(png), "--no-progress"]
    assert main(argv) == 0
    document = json.loads(out.read_text())
    assert document["rows"] == {"default": {}, "same": {}}
    for row in ("default", "same"):
        summary = document["summary"][row]
        assert summary["all"]["tasks"] == 2
        assert set(summary["shapes"]) == {"eq", "all", "threshold", "list"}
        assert len(summary["cells"]) == 16
        assert len(summary["curves"]["dense"]["eq"]) == 3
        assert len(summary["curves"]["sparse"]["eq"]) == 4
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "| eq | default |" in printed
    assert "| eq | same |" in printed
