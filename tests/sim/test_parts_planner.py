"""The parts planners: the prior reads memory's rules on each candidate's state, and the
openai planner answers from the listed placements."""

from __future__ import annotations

import json
import random
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sim_harness.cli import main
from sim_harness.memory import Memory, Vote
from sim_harness.parts.menu import candidates
from sim_harness.parts.shapes import PARTS
from sim_harness.parts.tray import Tray, place
from sim_harness.planners.parts_prior import PartsPriorParams, PartsPriorPlanner


class _AvoidSharing(Memory):
    """A principle: placing over covered cells fails."""

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        shared = (state if seen is None else seen).get("shared_cells", 0)
        return [Vote("failure", 0.95, rule_id="r1", tier="principle")] if shared else []


def _shares(memory: Memory, compliance: float) -> float:
    tray = Tray([place(PARTS["red-L"], 0, (0, 0))])
    offered = candidates(tray, PARTS["black-U"])
    by_text = {text: state for text, state, _ in offered}
    planner = PartsPriorPlanner(
        PartsPriorParams(overlap=1.0, grounding_noise=0.0, compliance=compliance)
    )
    rng = random.Random(5)
    picks = [planner.choose(offered, [], memory, rng) for _ in range(300)]
    return sum(1 for c in picks if by_text[c.text]["shared_cells"]) / len(picks)


def test_the_prior_follows_a_served_principle_against_sharing_cells() -> None:
    without = _shares(Memory(), 1.0)
    assert without > 0.3  # its own habit: it reaches over covered cells
    assert _shares(_AvoidSharing(), 1.0) < without / 3
    assert _shares(_AvoidSharing(), 0.0) > without * 0.7  # not listening, no change


def test_the_openai_planner_answers_from_the_listed_placements(tmp_path: Path) -> None:
    from tests.chat_server import Answer, chat_server

    first = candidates(Tray(), PARTS["red-L"])[0][0]
    out = tmp_path / "chat.json"
    with chat_server() as chat:
        chat.script(Answer(text=json.dumps({"action": first})))
        code = main(
            ["bench", "--task", "parts", "--episodes", "1", "--conditions", "none",
             "--planner", "openai", "--openai-base-url", chat.base_url, "--openai-model", "m",
             "--workers", "1", "--out", str(out), "--no-progress"]
        )  # fmt: skip
        prompts = chat.user_texts()
    assert code == 0
    result = json.loads(out.read_text())["results"][0]
    assert result["planner"] == "openai"
    assert "Place the six parts" in prompts[0]
    assert f"- {first}: 3 new cells, 0 shared" in prompts[0]
    assert result["curve"][0]["steps"] >= 1
