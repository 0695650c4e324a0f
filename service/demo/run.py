"""Play the stacking world against a PhysMem service through `physmem_client`, and say what
memory does, episode by episode."""

from __future__ import annotations

import random
import secrets
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from physmem_client import MemoryClient
from physmem_client.models import Action, Experience, Outcome, Rule, TaskCard
from physmem_client.predicates import evaluate

from service.demo.world import LAYERS, Box, World

ACTION = "place"
MAX_ATTEMPTS = 8
# A heavy, sturdy box high on the stack: where the first law bites and the second does not.
HEAVY_HIGH = {"layer": 4, "weight": "heavy", "fragile": False, "color": "red"}
TASK = TaskCard(
    name="stacking",
    description="Stack five boxes, one layer at a time, choosing one of three boxes each time.",
    actions=[ACTION],
    key_properties=["layer", "weight", "fragile"],
)

Say = Callable[[str], None]


@dataclass
class EpisodeLog:
    number: int
    attempts: int
    held: int
    principles: int
    hypotheses: int
    mean_rho: float | None
    heavy_rule_served: bool


@dataclass
class DemoRun:
    space: str
    change_at: int
    episodes: list[EpisodeLog] = field(default_factory=list)
    first_principle: int | None = None
    promoted: list[str] = field(default_factory=list)
    demoted: list[str] = field(default_factory=list)


def stale(expect: str | None, when: dict[str, Any]) -> bool:
    """Whether a rule says a sturdy heavy box high on the stack falls: true before the change
    only."""
    return expect == "failure" and evaluate(when, HEAVY_HIGH)


@dataclass
class _Planner:
    memory: MemoryClient
    rng: random.Random
    prompt_shown: set[str] = field(default_factory=set)
    say: Say = print

    def choose(self, boxes: list[Box], layer: int) -> tuple[Box, list[str], str | None]:
        """A random box, unless a served principle says placing it here fails: then another.
        A probe offered for a box is taken. Returns the box, the principles applied, the probe."""
        order = list(boxes)
        self.rng.shuffle(order)
        for box in order:
            state = box.state(layer)
            context = self.memory.context(action_type=ACTION, state=state)
            self._show(context.prompt_block, [p.id for p in context.principles])
            if context.probes:
                return box, [], context.probes[0].rule_id
            against = [
                p.id
                for p in context.principles
                if p.expect == "failure" and evaluate(p.when, state)
            ]
            if not against:
                return box, [p.id for p in context.principles], None
        return order[0], [], None

    def _show(self, block: str, principles: list[str]) -> None:
        new = set(principles) - self.prompt_shown
        if new:
            self.prompt_shown |= new
            self.say("  the planner is served this prompt block:")
            for line in block.strip().splitlines():
                self.say(f"    | {line}".rstrip())


def _rules(memory: MemoryClient) -> dict[str, Rule]:
    found = {r.id: r for r in memory.rules("hypothesis")}
    found |= {r.id: r for r in memory.rules("principle")}
    return found


def _served(rule: Rule | None) -> bool:
    return rule is not None and rule.tier == "principle" and rule.status == "active"


def _narrate_changes(
    before: dict[str, Rule], after: dict[str, Rule], run: DemoRun, number: int, say: Say
) -> None:
    for rule_id, rule in after.items():
        old = before.get(rule_id)
        quoted = f'"{rule.statement}"'
        if _served(rule) and not _served(old):
            say(f"  PROMOTED to principle {quoted} (confidence {rule.confidence:.2f})")
            run.promoted.append(rule.statement)
            if run.first_principle is None:
                run.first_principle = number
        elif _served(old) and not _served(rule):
            say(
                f"  DEMOTED {quoted}: {rule.contradict} observations against it now "
                f"(confidence {rule.confidence:.2f}); back under test"
            )
            run.demoted.append(rule.statement)
        elif rule.tier != "hypothesis":
            continue
        elif old is None and rule.status == "testing":
            say(f"  drafted hypothesis [{rule.type}] {quoted}")
        elif old is not None and rule.status == "refuted" and old.status != "refuted":
            say(f"  refuted {quoted} ({rule.support} for, {rule.contradict} against)")
        elif (
            old is not None
            and rule.status == "testing"
            and ((rule.support, rule.contradict) != (old.support, old.contradict))
        ):
            say(
                f"  testing {quoted}: {rule.support} for, {rule.contradict} against "
                f"(confidence {rule.confidence:.2f})"
            )
    for rule_id, old in before.items():
        if _served(old) and rule_id not in after:
            say(f'  DEMOTED "{old.statement}": later experience contradicts it')
            run.demoted.append(old.statement)


def play(memory: MemoryClient, episodes: int, seed: int, say: Say) -> DemoRun:
    """Creates a space of its own on the service ``memory`` talks to and plays ``episodes``."""
    space = f"stacking-demo-{secrets.token_hex(3)}"
    memory.create_space(space, TASK)
    memory.space = space
    world = World(seed=seed)
    planner = _Planner(memory, random.Random(seed + 1), say=say)
    run = DemoRun(space=space, change_at=episodes // 2 + 1)
    say(
        f"space {space}: stack {LAYERS} boxes per episode; a heavy box on layer 3 or higher "
        "crushes the stack (5% noise)"
    )
    rules: dict[str, Rule] = {}
    for number in range(1, episodes + 1):
        if number == run.change_at:
            world.changed = True
            say(f"episode {number}: THE PHYSICS CHANGE: heavy boxes now hold, fragile boxes break")
        attempts = held = 0
        failures: list[str] = []
        while held < LAYERS and attempts < MAX_ATTEMPTS:
            layer = held + 1
            box, applied, probe = planner.choose(world.boxes(), layer)
            success = world.place(box, layer)
            memory.record(
                Experience(
                    client_id=f"ep{number}-s{attempts}",
                    episode=str(number),
                    step=attempts,
                    action=Action(
                        type=ACTION,
                        args={"box": box.name},
                        text=f"place {box.name} on layer {layer}",
                    ),
                    outcome=Outcome(success=success, fail_tag=None if success else "fell"),
                    symbolic_state=box.state(layer),
                    applied_principles=applied,
                    probe_of=probe,
                )
            )
            attempts += 1
            held += success
            if not success:
                kind = ("fragile " if box.fragile else "") + box.weight
                failures.append(f"{kind} box on layer {layer}")
        ended = memory.end_episode(str(number), success=held == LAYERS)
        memory.consolidate()
        after = _rules(memory)
        fell = f"; fell: {', '.join(failures)}" if failures else ""
        say(
            f"episode {number}: {held} of {attempts} placements held, "
            f"{attempts} experiences recorded{fell}"
        )
        _narrate_changes(rules, after, run, number, say)
        rules = after
        served = memory.context(action_type=ACTION, state=HEAVY_HIGH).principles
        run.episodes.append(
            EpisodeLog(
                number=number,
                attempts=attempts,
                held=held,
                principles=sum(
                    r.tier == "principle" and r.status == "active" for r in after.values()
                ),
                hypotheses=sum(
                    r.tier == "hypothesis" and r.status == "testing" for r in after.values()
                ),
                mean_rho=ended.mean_rho,
                heavy_rule_served=any(stale(p.expect, p.when) for p in served),
            )
        )
    resonance = {str(r["episode"]): r.get("mean_rho") for r in memory.stats().resonance}
    for log in run.episodes:
        log.mean_rho = resonance.get(str(log.number), log.mean_rho)
    return run
