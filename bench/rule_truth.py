"""How right a served rule really is on a generated task, and whether it covers a hidden law.

True reliability of a rule: among experiences drawn from the task's own distribution that the
rule matches (its action taken while its ``when`` holds), the probability that the outcome is
the one the rule predicts. States are sampled; the outcome's probability for each sampled state
is known exactly from the task, so the estimate only carries the sampling error of the states.
Actions are taken uniformly and independently of the state, so a rule about several actions
weighs them equally. Predicates are evaluated with the client library's evaluator, the same
one the service uses.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt
from physmem_client.predicates import canonical, compile_predicate

from bench.synthetic_tasks import Law, Task

Mask = npt.NDArray[np.bool_]


class TaskTruth:
    """Samples of one task's states, and cached masks of the predicates seen on them."""

    def __init__(self, task: Task, samples: int = 4000, per_law: int = 500) -> None:
        self.task = task
        rng = random.Random(f"{task.seed}:{task.index}:truth")
        self.states = [task.state(rng) for _ in range(samples)]
        self.success = {
            action: np.array([task.p_success(action, s) for s in self.states])
            for action in task.actions
        }
        # Coverage of a law is measured on states where its condition holds: rejection
        # sampling from the same distribution, so each law gets ``per_law`` of them.
        self.law_states: list[list[dict[str, Any]]] = []
        for holds in task.matchers:
            kept: list[dict[str, Any]] = []
            while len(kept) < per_law:
                state = task.state(rng)
                if holds(state):
                    kept.append(state)
            self.law_states.append(kept)
        self._masks: dict[tuple[int, str], Mask] = {}

    def _mask(self, when: dict[str, Any] | None, pool: int = -1) -> Mask:
        key = (pool, canonical(when))
        mask = self._masks.get(key)
        if mask is None:
            states = self.states if pool < 0 else self.law_states[pool]
            matches = compile_predicate(when)
            mask = np.fromiter((matches(s) for s in states), dtype=bool, count=len(states))
            self._masks[key] = mask
        return mask

    def reliability(self, rule: Mapping[str, Any]) -> float | None:
        """None for a rule that predicts no outcome, speaks of no action of the task, or
        matches none of the sampled states."""
        expect = rule.get("expect")
        if expect not in ("success", "failure"):
            return None
        actions = [a for a in rule.get("actions") or self.task.actions if a in self.success]
        mask = self._mask(rule.get("when"))
        matched = int(mask.sum())
        if not actions or matched == 0:
            return None
        right = 0.0
        for action in actions:
            p = self.success[action][mask]
            right += float(p.sum() if expect == "success" else (1.0 - p).sum())
        return right / (matched * len(actions))

    def coverage(self, rule: Mapping[str, Any], law: int) -> float:
        """The share of states where law ``law``'s condition holds that the rule matches."""
        return float(self._mask(rule.get("when"), law).mean())

    def captures(self, rule: Mapping[str, Any], law: int, reliable: float, covers: float) -> bool:
        """Whether ``rule`` states law ``law``: the law's action, the law's outcome, a
        condition that covers the law's, and a true reliability of at least ``reliable``."""
        hidden: Law = self.task.laws[law]
        actions = rule.get("actions") or []
        if actions and hidden.action not in actions:
            return False
        if rule.get("expect") != hidden.expect or self.coverage(rule, law) < covers:
            return False
        truth = self.reliability(rule)
        return truth is not None and truth >= reliable
