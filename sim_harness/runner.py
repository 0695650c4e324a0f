"""Runs a benchmark cell (one difficulty x one memory condition) episode by episode.

Cells are independent: each has its own space on the service, its own seeded planner, and
the same boards as every other cell of its difficulty (episode i of seed s is the same board
and start everywhere), so conditions differ only in their memory.
"""

from __future__ import annotations

import random
import statistics
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import TYPE_CHECKING, Any, cast

from physmem_client.models import Transfer
from physmem_client.predicates import compile_predicate
from physmem_client.prompt import compose

from sim_harness.memory import TRANSFER, Factory, Memory, Recorded, Served, Step, tokens
from sim_harness.tasks import Environment, Task, task_named

if TYPE_CHECKING:
    from sim_harness.bricks.env import BrickInsertionEnv


@dataclass(frozen=True)
class Cell:
    difficulty: str
    condition: str
    episodes: int
    seed: int
    server: str
    key: str
    planner: str = "prior"
    executor: str = "symbolic"
    drift_at: int | None = None
    params: dict[str, float] = field(default_factory=dict)
    openai: dict[str, Any] = field(default_factory=dict)
    space_config: dict[str, float] = field(default_factory=dict)
    task: str = "brick"  # which task (sim_harness.tasks); ``difficulty`` is one of its levels
    trace: bool = False  # keep every step of a scored task's episodes in the results

    @property
    def space(self) -> str:
        name = f"sim-{self.seed}-{self.difficulty}-{self.planner}-{self.executor}"
        return name if self.task == "brick" else f"{self.task}-{name}"


@dataclass
class EpisodeResult:
    index: int
    success: bool
    steps: int
    rho: float | None
    principles: int
    hypotheses: int
    prompt_tokens: float  # mean per decision, the whole planner prompt
    memory_tokens: float  # mean per decision, the memory part of it
    drifted: bool
    stale_served: int
    failures: dict[str, int] = field(default_factory=dict)
    probes: int = 0  # decisions that took a probe memory offered
    # After a drift: inserts whose outcome contradicted a principle the drift made stale.
    stale_contradictions: int = 0
    # Of ``stale_served``, those still served as principles (not demoted to hypotheses).
    stale_principles_served: int = 0
    # Of ``stale_contradictions``, those made up to the last decision of the episode that a
    # stale principle reached as a principle (a rule demoted mid-episode stops there), and
    # as a principle or hypothesis.
    stale_contradictions_as_principle: int = 0
    stale_contradictions_reached: int = 0
    # Per stale principle: [its contradictions in the episode, those up to the last decision
    # it reached as a principle (-1: it reached none as a principle)].
    stale_rules: dict[str, list[int]] = field(default_factory=dict)
    score: float | None = None  # the episode's score, for tasks that have one
    # On request, for scored tasks, every step: the action, its state, its score and tag.
    trace: list[dict[str, Any]] | None = None


def failure_kind(state: dict[str, Any], fail_tag: str | None) -> str:
    """Why an action did nothing, in the words of the task (for the failure breakdown)."""
    kind = str(state.get("action_type"))
    if kind == "insert" and fail_tag == "no_progress":
        if state.get("target_blocked_by_colors"):
            return "insert_blocked"
        return "insert_unseated" if state.get("target_orientation") != "lying" else "insert_turned"
    if kind == "insert" and state.get("target_orientation") == "lying":
        return "insert_turned"
    return f"{kind}_{fail_tag or 'failed'}"


def episode_seed(seed: int, index: int) -> int:
    return seed * 1_000_003 + index


def _planner(cell: Cell, task: Task) -> Any:
    if cell.planner not in task.planners:
        raise ValueError(f"the {task.name} task has no planner {cell.planner!r}")
    if cell.planner == "prior":
        return task.make_prior(cell.params)
    if cell.planner == "oracle":
        from sim_harness.planners.oracle import Oracle

        return Oracle()
    if cell.planner == "openai":
        from sim_harness.planners.chat import ChatPlanner

        return ChatPlanner(
            **cell.openai,
            max_tokens=task.chat_max_tokens,
            task=task.planner_task,
            actions=task.action_menu,
        )
    raise ValueError(f"unknown planner {cell.planner!r}")


def _says(when: Mapping[str, Any], value: str) -> bool:
    """Whether a rule's condition requires the brick to be turned ``value`` (a condition
    of its own, or one of an ``all``)."""
    parts = when.get("all", [when])
    return any(
        p.get("key") == "target_orientation" and p.get("op") == "eq" and p.get("value") == value
        for p in parts
    )


def stale(rule: Served) -> bool:
    """A principle the drift makes false: it expects an insert to fail because the brick lies
    on its side, or to succeed because it is upright (after the drift lying bricks fit)."""
    if rule.tier != "principle" or (rule.actions and "insert" not in rule.actions):
        return False
    return (rule.expect == "failure" and _says(rule.when, "lying")) or (
        rule.expect == "success" and _says(rule.when, "upright")
    )


def train_prior(cell: Cell, task: Task) -> tuple[Transfer, dict[str, Any]]:
    """The prior knowledge of a transfer cell: a PhysMem run of as many episodes on the task's
    in-distribution level, with the cell's seed (the same episodes as that level's ``physmem``
    cell), in a space of its own; its principles at the end, and a summary of the run."""
    source = replace(
        cell, difficulty=task.default_level, condition="physmem", drift_at=None, trace=False
    )
    prefix = f"{cell.space}-{cell.condition}-prior"
    memory = Factory(cell.server, cell.key, prefix, dict(cell.space_config), task.card).make(
        "physmem"
    )
    planner = _planner(source, task)
    env = task.make_env(source.difficulty, source.executor)
    results: list[EpisodeResult] = []
    try:
        for index in range(source.episodes):
            results.append(_episode(source, task, index, env, memory, planner, False, {})[0])
        exported = cast(Recorded, memory).client.export()
    finally:
        memory.close()
        env.close()
    summary = {
        "level": source.difficulty,
        "episodes": len(results),
        "success_rate": round(statistics.fmean(r.success for r in results), 4),
        "principles": [rule.statement for rule in exported.principles],
    }
    if task.scored and results:
        summary["mean_score"] = round(statistics.fmean(float(r.score or 0) for r in results), 3)
    return Transfer(principles=exported.principles), summary


def run_cell(cell: Cell, progress: Callable[[int], None] = lambda _: None) -> dict[str, Any]:
    task = task_named(cell.task)
    if cell.condition not in task.conditions:
        raise ValueError(f"the {task.name} task has no condition {cell.condition!r}")
    prior: Transfer | None = None
    prior_summary: dict[str, Any] | None = None
    if cell.condition in TRANSFER:
        prior, prior_summary = train_prior(cell, task)
    factory = Factory(cell.server, cell.key, cell.space, dict(cell.space_config), task.card)
    memory: Memory = factory.make(cell.condition, prior)
    planner = _planner(cell, task)
    env = task.make_env(cell.difficulty, cell.executor)
    results: list[EpisodeResult] = []
    # The principles served to decisions before the drift that the drift makes false.
    snapshot: dict[str, Served] = {}
    started = time.perf_counter()
    learned: list[dict[str, Any]] = []
    try:
        for index in range(cell.episodes):
            drifted = cell.drift_at is not None and index >= cell.drift_at
            result, served = _episode(cell, task, index, env, memory, planner, drifted, snapshot)
            results.append(result)
            if not drifted:
                snapshot.update((rule.rule_id, rule) for rule in served if stale(rule))
            progress(1)
        learned = memory.learned()
    finally:
        memory.close()
        env.close()
    seconds = time.perf_counter() - started
    summary = _summary(cell, task, results, seconds)
    if cell.drift_at is not None and cell.drift_at < len(results):
        summary["drift"] = _drift_report(results, cell.drift_at, len(snapshot))
    if prior_summary is not None:
        summary["prior"] = prior_summary
    if learned:
        summary["learned"] = learned
    reads = getattr(memory, "context_reads", None)
    if reads is not None and results:
        summary["context_reads_per_episode"] = round(reads / len(results), 1)
    return summary


def _episode(
    cell: Cell,
    task: Task,
    index: int,
    env: Environment,
    memory: Memory,
    planner: Any,
    drifted: bool,
    snapshot: dict[str, Served],
) -> tuple[EpisodeResult, list[Served]]:
    """One episode, and the rules served to its decisions."""
    label = f"{cell.condition}-{index}"
    options = task.reset_options(episode_seed(cell.seed, index), cell.difficulty, drifted)
    observation, info = env.reset(options=options)
    memory.begin(label)
    rng = random.Random(episode_seed(cell.seed, index) * 7 + 1)
    history: list[tuple[str, bool]] = []
    prompt_tokens: list[int] = []
    memory_tokens: list[int] = []
    number = 0
    success = False
    score: float | None = None
    trace: list[dict[str, Any]] | None = [] if task.scored and cell.trace else None
    failures: dict[str, int] = {}
    probes = 0
    contradictions = 0
    through_principle = through_any = 0  # contradictions up to the last stale decision
    stale_tests = (
        [(rid, compile_predicate(rule.when), rule.expect) for rid, rule in snapshot.items()]
        if drifted
        else []
    )
    per_rule: dict[str, list[int]] = {rid: [0, -1] for rid, *_ in stale_tests}
    while True:
        candidates = info["candidates"]
        applied: tuple[tuple[str, str], ...] = ()
        probe_of: str | None = None
        if cell.planner == "oracle":
            text = planner.act(cast("BrickInsertionEnv", env).world).text
        elif cell.planner == "openai":
            text = planner.choose(observation["text"], candidates, memory, history)
        else:
            choice = planner.choose(candidates, history, memory, rng)
            text, applied, probe_of = choice.text, choice.applied, choice.probe_of
            probes += probe_of is not None
        context = memory.decision_context(candidates)
        block = context.prompt_block if context is not None else memory.prompt_text(candidates)
        stale_here = (
            [(r.tier, r.id) for r in (*context.principles, *context.hypotheses) if r.id in snapshot]
            if drifted and context is not None
            else []
        )
        base = compose(
            task=task.planner_task, actions=dict(task.action_menu), state=observation["text"]
        )
        memory_tokens.append(tokens(block))
        prompt_tokens.append(base.token_estimate + tokens(block))
        memory.decided()
        observation, _, terminated, truncated, info = env.step(text)
        worked = info["error_code"] == 0 and info["progress"]
        history.append((info["action"], worked))
        acted = info["symbolic_state"]
        if trace is not None:
            trace.append(
                {
                    "action": info["action"],
                    "state": acted,
                    "step_score": info.get("step_score"),
                    "fail_tag": info["fail_tag"],
                }
            )
        if acted.get("action_type") == "insert":
            for rid, holds, expect in stale_tests:
                if holds(acted) and worked == (expect == "failure"):
                    contradictions += 1
                    per_rule[rid][0] += 1
        if stale_here:
            through_any = contradictions
            if any(tier == "principle" for tier, _ in stale_here):
                through_principle = contradictions
            for tier, rid in stale_here:
                if tier == "principle":
                    per_rule[rid][1] = per_rule[rid][0]
        if not worked:
            cause = task.failure_kind(info["symbolic_state"], info["fail_tag"])
            failures[cause] = failures.get(cause, 0) + 1
        memory.observe(
            Step(
                label,
                number,
                info["symbolic_state"]["action_type"],
                info["action"],
                info["symbolic_state"],
                worked,
                info["error_code"],
                info["fail_tag"],
                applied,
                probe_of,
                tuple(info.get("in_the_way_of", ())),
                info.get("args"),
            )
        )
        number += 1
        if terminated or truncated:
            success = bool(info["success"])
            score = info.get("score")
            break
    served = memory.served()
    memory.end(label, success)
    result = EpisodeResult(
        index=index,
        success=success,
        steps=number,
        rho=getattr(memory, "last_rho", None),
        principles=sum(1 for rule in served if rule.tier == "principle"),
        hypotheses=sum(1 for rule in served if rule.tier == "hypothesis"),
        prompt_tokens=statistics.fmean(prompt_tokens),
        memory_tokens=statistics.fmean(memory_tokens),
        drifted=drifted,
        stale_served=sum(1 for rule in served if rule.rule_id in snapshot) if drifted else 0,
        failures=failures,
        probes=probes,
        stale_contradictions=contradictions,
        stale_contradictions_as_principle=through_principle,
        stale_contradictions_reached=through_any,
        stale_rules={rid: counts for rid, counts in per_rule.items() if counts != [0, -1]},
        stale_principles_served=sum(
            1 for rule in served if rule.rule_id in snapshot and rule.tier == "principle"
        )
        if drifted
        else 0,
        score=score,
        trace=trace,
    )
    return result, served


def _drift_report(results: list[EpisodeResult], drift_at: int, stale_count: int) -> dict[str, Any]:
    """How memory met the drift. A principle reaches an episode only when one of its
    decisions is in a state the principle speaks of, so "no longer served" is the episode
    after the last one a stale principle reached (None: one still did in the last ten)."""
    before = [r.success for r in results[:drift_at]][-20:]
    level = statistics.fmean(before) if before else 0.0
    after = results[drift_at:]
    window = 10

    def unserved_after(reached: list[int]) -> tuple[int | None, int]:
        """(episodes until none is served, None: one still was in the last ten; the episodes
        to count contradictions over)."""
        unserved: int | None = reached[-1] + 1 if reached else 0
        if reached and reached[-1] >= len(after) - window:
            unserved = None
        return unserved, len(after) if unserved is None else unserved

    def until_last_decision(unserved: int | None, through: Callable[[EpisodeResult], int]) -> int:
        """The contradictions until the last decision a stale rule reached: every one of the
        episodes before its episode, and of that one those up to that decision (all of them
        while one is still served at the end)."""
        if unserved is None:
            return sum(r.stale_contradictions for r in after)
        if unserved == 0:
            return 0
        whole = sum(r.stale_contradictions for r in after[: unserved - 1])
        return whole + through(after[unserved - 1])

    reached = [r.index - drift_at for r in after if r.stale_served]
    unserved, until = unserved_after(reached)
    as_principle, until_principle = unserved_after(
        [r.index - drift_at for r in after if r.stale_principles_served]
    )
    recovered = None
    for start in range(len(after) - window + 1):
        if statistics.fmean(r.success for r in after[start : start + window]) >= level - 0.1:
            recovered = start + window
            break
    return {
        "drift_at": drift_at,
        "success_before": round(level, 3),
        "stale_principles_at_drift": stale_count,
        "episodes_reached_by_a_stale_principle": len(reached),
        "episodes_until_stale_unserved": unserved,
        # What it took: the observations that contradicted a stale principle until the last
        # decision one reached (and, as first measured, through the end of that episode).
        "contradictions_until_stale_unserved": until_last_decision(
            unserved, lambda r: r.stale_contradictions_reached
        ),
        "contradictions_through_last_stale_episode": sum(
            r.stale_contradictions for r in after[:until]
        ),
        # The same, counting only what is still served as a principle: a demoted stale rule is
        # served as a hypothesis under test until it is refuted.
        "episodes_until_no_stale_principle": as_principle,
        "contradictions_until_no_stale_principle": until_last_decision(
            as_principle, lambda r: r.stale_contradictions_as_principle
        ),
        "contradictions_through_last_stale_principle_episode": sum(
            r.stale_contradictions for r in after[:until_principle]
        ),
        # Per stale principle, its own contradictions until the last decision it reached as a
        # principle: the target's "a stale principle is dropped in a few observations".
        "contradictions_per_stale_principle": _per_principle(after),
        "probe_share_before": round(
            sum(r.probes for r in results[:drift_at])
            / max(1, sum(r.steps for r in results[:drift_at])),
            4,
        ),
        "success_after": round(statistics.fmean(r.success for r in after), 3) if after else None,
        "episodes_until_recovered": recovered,
    }


def _per_principle(after: list[EpisodeResult]) -> dict[str, int]:
    """For each stale principle, the observations that contradicted it until the last
    decision it reached as a principle (all of them if that was in the last ten episodes)."""
    found: dict[str, int] = {}
    ids = {rid for r in after for rid in r.stale_rules}
    for rid in sorted(ids):
        counts = [r.stale_rules.get(rid, [0, -1]) for r in after]
        served = [n for n, (_, through) in enumerate(counts) if through >= 0]
        if not served:
            found[rid] = 0
        elif served[-1] >= len(after) - 10:
            found[rid] = sum(c for c, _ in counts)
        else:
            last = served[-1]
            found[rid] = sum(c for c, _ in counts[:last]) + counts[last][1]
    return found


def _total_failures(results: list[EpisodeResult]) -> dict[str, float]:
    """Wasted actions per episode, by cause."""
    totals: dict[str, int] = {}
    for result in results:
        for cause, count in result.failures.items():
            totals[cause] = totals.get(cause, 0) + count
    return {k: round(v / max(1, len(results)), 2) for k, v in sorted(totals.items())}


def _curve(result: EpisodeResult) -> dict[str, Any]:
    row = asdict(result)
    for key in ("score", "trace"):
        if row[key] is None:
            del row[key]  # tasks without a score keep their results as they were
    return row


def _summary(
    cell: Cell, task: Task, results: list[EpisodeResult], seconds: float
) -> dict[str, Any]:
    summary: dict[str, Any] = {
        "task": task.name,
        "difficulty": cell.difficulty,
        "condition": cell.condition,
        "planner": cell.planner,
        "executor": cell.executor,
        "episodes": len(results),
        "seed": cell.seed,
        "success_rate": round(statistics.fmean(r.success for r in results), 4) if results else 0.0,
        "mean_steps": round(statistics.fmean(r.steps for r in results), 2) if results else 0.0,
        "prompt_tokens": round(statistics.fmean(r.prompt_tokens for r in results), 1),
        "memory_tokens": round(statistics.fmean(r.memory_tokens for r in results), 1),
        "failures": _total_failures(results),
        "probe_share": round(
            sum(r.probes for r in results) / max(1, sum(r.steps for r in results)), 4
        ),
        "seconds": round(seconds, 2),
        "episodes_per_second": round(len(results) / seconds, 2) if seconds else None,
        "params": task.prior_params(cell.params) if cell.planner == "prior" else {},
        "curve": [_curve(r) for r in results],
    }
    if task.scored and results:
        summary["mean_score"] = round(statistics.fmean(float(r.score or 0) for r in results), 3)
    return summary
