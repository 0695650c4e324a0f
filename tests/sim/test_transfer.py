"""The transfer conditions: prior knowledge is what a PhysMem run on the in-distribution level
learned, imported into the cell's own space; ``transfer`` serves it frozen, ``transfer-adapt``
runs the loop on it. The table that crosses them; and PhysMem using a share of its experience."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from physmem_client import MemoryClient

from sim_harness.local_service import local_service
from sim_harness.memory import kept
from sim_harness.runner import Cell, run_cell
from sim_harness.transfer import transfer_table


@pytest.fixture(scope="module")
def service() -> Iterator[tuple[str, str]]:
    with local_service() as running:
        yield running


def _space(url: str, key: str, cell: Cell) -> MemoryClient:
    return MemoryClient(url, key, f"{cell.space}-{cell.condition}")


def test_prior_knowledge_is_the_in_distribution_runs_principles(service: tuple[str, str]) -> None:
    url, key = service
    source = run_cell(Cell("seen", "physmem", 4, 1, url, key, task="stack"))
    learned = {rule["statement"] for rule in source.get("learned", [])}
    assert learned, "the in-distribution run must end with a principle for this test to mean much"
    frozen_cell = Cell("unseen", "transfer", 4, 1, url, key, task="stack")
    frozen = run_cell(frozen_cell)
    adapted_cell = Cell("unseen", "transfer-adapt", 4, 1, url, key, task="stack")
    adapted = run_cell(adapted_cell)
    for result in (frozen, adapted):
        # The prior run is the in-distribution cell of the same seed, episode for episode.
        assert result["prior"]["level"] == "seen"
        assert result["prior"]["mean_score"] == source["mean_score"]
        assert set(result["prior"]["principles"]) == learned
    # Frozen: the imported principles are served as they came, and nothing else is learned.
    assert {rule["statement"] for rule in frozen["learned"]} == learned
    assert all(rule["source"] == "import" for rule in frozen["learned"])
    configs = {}
    for cell in (frozen_cell, adapted_cell):
        client = _space(url, key, cell)
        try:
            configs[cell.condition] = client.get_space().config
            assert len(client.experiences(limit=100)) > 0  # both record what they do
        finally:
            client.close()
    assert configs["transfer"]["verification"] is False
    assert configs["transfer"]["episodic"] is False
    assert configs["transfer-adapt"]["verification"] is True
    assert configs["transfer-adapt"]["episodic"] is True


def test_the_brick_task_has_no_transfer_condition() -> None:
    with pytest.raises(ValueError, match="no condition 'transfer'"):
        run_cell(Cell("medium", "transfer", 1, 1, "http://unused", "unused"))


def _result(task: str, level: str, condition: str, seed: int, score: float) -> dict[str, object]:
    return {
        "task": task,
        "difficulty": level,
        "condition": condition,
        "seed": seed,
        "mean_score": score,
        "success_rate": 0.5,
    }


def test_the_table_crosses_prior_and_adaptation_per_task_level() -> None:
    results = [
        _result(task, level, condition, seed, score + seed)
        for task, level in (("ball", "tennis"), ("stack", "unseen"))
        for score, condition in enumerate(("none", "physmem", "transfer", "transfer-adapt"))
        for seed in (1, 3)
    ]
    lines = transfer_table(results).splitlines()
    assert lines[0] == (
        "| prior | adapt | condition | ball, tennis (2 seeds) | stack, unseen (2 seeds) |"
    )
    rows = {line.split(" | ")[2]: line for line in lines[2:6]}
    assert list(rows) == ["none", "physmem", "transfer", "transfer-adapt"]
    assert rows["transfer"].startswith("| yes | no |")
    assert rows["physmem"].startswith("| no | yes |")
    # Scores 2 + seed over seeds 1 and 3: mean 4, spread 1.4; the paper's figures beside.
    assert "4.0 ±1.4, 50% ±0% (2.9, 1/10)" in rows["transfer"]
    assert "(12.3, 9/10)" in rows["transfer-adapt"]
    assert "(seeds 1, 3)" in lines[-1]


def test_a_share_of_experience_records_about_that_share_of_the_steps(
    service: tuple[str, str],
) -> None:
    url, key = service
    cells = {c: Cell("soccer", c, 6, 2, url, key, task="ball") for c in ("physmem-25", "physmem")}
    steps = {}
    stored = {}
    for condition, cell in cells.items():
        result = run_cell(cell)
        steps[condition] = sum(e["steps"] for e in result["curve"])
        client = _space(url, key, cell)
        try:
            stored[condition] = client.experiences(limit=500)
        finally:
            client.close()
    assert len(stored["physmem"]) == steps["physmem"]
    share = len(stored["physmem-25"]) / steps["physmem-25"]
    assert 0.05 < share < 0.5, share
    # The draw is fixed per step: the recorded steps are exactly those ``kept`` names.
    assert all(kept(e.client_id or "", 0.25) for e in stored["physmem-25"])


def test_kept_draws_a_share_and_keeps_everything_at_one() -> None:
    ids = [f"sim-physmem-25-{e}-{n}" for e in range(50) for n in range(8)]
    assert all(kept(i, 1.0) for i in ids)
    assert not any(kept(i, 0.0) for i in ids)
    assert 0.2 < sum(kept(i, 0.25) for i in ids) / len(ids) < 0.3
    assert [kept(i, 0.5) for i in ids] == [kept(i, 0.5) for i in ids]
