"""The service's prompt block inside a whole planner prompt, as a robot's planner builds it:
the memory a real server serves reads as the paper's prompt expects, in the composer's eight
sections, with nothing of the wire format leaking into it."""

from __future__ import annotations

import re

from physmem_client import MemoryClient, RuleDraft, TaskCard, compose
from physmem_client.prompt import SECTIONS

from tests.clients.conftest import FAST
from tests.conftest import ADMIN
from tests.e2e.server import Server

STATE = {
    "action_type": "insert",
    "target_signature": "long beam",
    "target_blocked_by_colors": ["green"],
    "holding_signature": "long beam",
    "progress": 0.25,
}
RULES = [
    ("principle", 0.95, "AVOID", "Do not insert a brick while another brick blocks its slot."),
    ("principle", 0.7, "SEQUENCE", "Insert the green brick before the blue one."),
    ("hypothesis", 0.5, "GENERAL", "Reorient a brick that lies on its side before inserting it."),
]


def test_the_prompt_block_reads_well_inside_the_planner_prompt(server: Server) -> None:
    with MemoryClient(server.url, ADMIN, "bricks", retry=FAST) as client:
        client.create_space("bricks", TaskCard(name="bricks", actions=["insert", "reorient"]))
        for tier, confidence, kind, statement in RULES:
            draft = RuleDraft(
                type=kind, statement=statement, actions=["insert"], confidence=confidence
            )
            client.add_rule(draft, tier=tier)
        context = client.context("insert", STATE)
        prompt = compose(
            task="Put every brick into the board.",
            actions={"insert": "put the held brick in", "reorient": "turn the held brick"},
            state=STATE,
            context=context,
            guidance=["Clear what blocks a slot before inserting."],
            last_actions=["insert", "insert", "insert"],
            last_outcomes=[False, False, False],
        )
    text = prompt.text
    # The eight sections, in order, each once.
    headings = re.findall(r"^## (.+)$", text, flags=re.MULTILINE)
    assert headings == list(SECTIONS)
    # The service's block and the composer's memory sections carry the same lines.
    block_lines = [line for line in context.prompt_block.splitlines() if re.match(r"^\d+\.", line)]
    prompt_lines = [line for line in text.splitlines() if re.match(r"^\d+\. \[", line)]
    assert block_lines == prompt_lines
    assert prompt_lines == [
        "1. [95%] [AVOID] Do not insert a brick while another brick blocks its slot.",
        "2. [70%] [SEQUENCE] Insert the green brick before the blue one.",
        "1. [TESTING] Reorient a brick that lies on its side before inserting it.",
    ]
    long_term = text.index("## Long-term memory")
    working = text.index("## Working memory")
    assert long_term < text.index("[95%]") < working < text.index("[TESTING]")
    # The planner sees its state as lines, and the warning about its loop.
    assert "- target_blocked_by_colors: ['green']" in text
    assert "'insert' 3 times in a row" in text
    # Nothing of the wire format: no ids, no JSON, no Python reprs of models.
    for leak in ('{"', "ServedRule", "confidence=", "None", context.principles[0].id):
        assert leak not in text, leak
    # Memory stays a small part of the prompt (the paper serves a few hundred tokens).
    assert context.token_estimate < 120
    assert prompt.token_estimate < 400
