from __future__ import annotations

from service.loop.retrieval import (
    Line,
    confidence_tier,
    estimate_tokens,
    prompt_block,
    recent_resonance,
    score,
)


def test_confidence_tiers_follow_the_paper() -> None:
    assert [confidence_tier(c) for c in (0.85, 0.849, 0.6, 0.599)] == [
        "HIGH",
        "MEDIUM",
        "MEDIUM",
        "LOW",
    ]


def test_score_multiplies_its_factors() -> None:
    assert score(0.5, 0.8, 0.5, [True, False, True, True]) == 0.5 * 0.8 * 0.5 * 0.75
    assert recent_resonance([]) == 1.0


def test_prompt_block_has_the_planner_layout() -> None:
    block = prompt_block(
        [Line("AVOID", "Do not insert a brick while another blocks its slot.", 0.95)],
        [Line("SEQUENCE", "Reorienting twice does not fix a blocked insert.", 0.5)],
    )
    assert block == (
        "## Learned Principles (Apply these!)\n\n"
        "1. [95%] [AVOID] Do not insert a brick while another blocks its slot.\n\n"
        "## Hypotheses (Consider but verify)\n\n"
        "1. [TESTING] Reorienting twice does not fix a blocked insert.\n"
    )


def test_empty_memory_says_nothing() -> None:
    assert prompt_block([], []) == ""
    assert estimate_tokens("") == 0
    assert estimate_tokens("abcde") == 2
