"""One consolidation cycle over plain data: attribute, judge, fold, cluster, draft.

The caller fetches rules and experiences and stores what comes back; nothing here touches a
database, so every rule of the loop can be tested with a handful of values.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service.loop.attribution import Record, attribute
from service.loop.clustering import cluster
from service.loop.rules import Observed, RuleView, consistent, fingerprint, index_key
from service.loop.verification import (
    Thresholds,
    Verdict,
    demoted,
    judge_hypothesis,
    judge_principle,
)
from service.reflection.base import Brief, Case, Draft, DraftFailed


@dataclass(frozen=True, slots=True)
class CycleSettings:
    thresholds: Thresholds = field(default_factory=Thresholds)
    cluster_min_size: int = 2
    cluster_similarity: float = 0.6
    hypotheses_per_cluster: int = 2
    draft_accuracy: float | None = None  # None: drafts need the purity promotion needs
    initial_confidence: float = 0.5
    hypothesis_ttl_episodes: int = 100
    resonance: bool = True
    verification: bool = True
    folding: bool = True
    episodic: bool = True


@dataclass(frozen=True, slots=True)
class Held:
    """A rule as the cycle sees it."""

    view: RuleView
    record: Record
    attributed_through: int
    pinned: bool
    created_episode: int


@dataclass(frozen=True, slots=True)
class Stored:
    case: Case
    surprise: bool


@dataclass(frozen=True, slots=True)
class Judged:
    id: str
    record: Record
    attributed_through: int
    verdict: Verdict
    fold: tuple[int, ...] = ()


Embed = Callable[[Sequence[Case]], NDArray[np.float32]]
DraftFn = Callable[[Brief], list[Draft]]


class _Index:
    """New experiences by action type and by (key, value), so each rule only looks at those
    that could match it."""

    def __init__(self, experiences: Sequence[Stored]) -> None:
        self.experiences = experiences
        self.by_action: dict[str, list[int]] = {}
        self.by_value: dict[tuple[str, tuple[str, Any]], set[int]] = {}
        for n, stored in enumerate(experiences):
            self.by_action.setdefault(stored.case.action_type, []).append(n)
            for key, value in stored.case.state.items():
                indexed = index_key(value)
                if indexed is not None:
                    self.by_value.setdefault((key, indexed), set()).add(n)

    def candidates(self, rule: RuleView) -> list[int]:
        if rule.actions:
            pool = [n for action in rule.actions for n in self.by_action.get(action, ())]
        else:
            pool = list(range(len(self.experiences)))
        for key, value in rule.requires:
            having = self.by_value.get((key, value), set())
            pool = [n for n in pool if n in having]
            if not pool:
                break
        return sorted(pool)


def judge(
    held: Sequence[Held], experiences: Sequence[Stored], episode: int, settings: CycleSettings
) -> list[Judged]:
    """Attribute every new matching experience to each rule, then decide its tier."""
    t = settings.thresholds
    judged: list[Judged] = []
    newest = max((s.case.id for s in experiences), default=0)
    index = _Index(experiences)
    for rule in held:
        verdicts: list[tuple[int, bool]] = []
        for n in index.candidates(rule.view):
            stored = experiences[n]
            if stored.case.id <= rule.attributed_through:
                continue
            observed = Observed(stored.case.action_type, stored.case.state, stored.case.success)
            ok = consistent(rule.view, observed)
            if ok is not None:
                verdicts.append((stored.case.id, ok))
        record = attribute(rule.record, verdicts, t.demote_window)
        through = max(rule.attributed_through, newest)
        verdict = Verdict.KEEP
        if rule.view.tier == "hypothesis":
            verdict = judge_hypothesis(record, t) if rule.view.verifiable else Verdict.KEEP
            if verdict is Verdict.KEEP and episode - rule.created_episode > (
                settings.hypothesis_ttl_episodes
            ):
                verdict = Verdict.REFUTE  # expired untested or undecided
        elif settings.verification and not rule.pinned:
            verdict = judge_principle(record, t)
        if verdict is Verdict.DEMOTE:
            record = demoted(record, t, settings.initial_confidence)
        fold: tuple[int, ...] = ()
        if settings.folding:
            agreeing = tuple(eid for eid, ok in verdicts if ok)
            if verdict is Verdict.PROMOTE:
                fold = tuple(dict.fromkeys((*record.evidence, *agreeing)))
            elif rule.view.tier == "principle" and verdict is Verdict.KEEP:
                fold = agreeing
        if verdicts or verdict is not Verdict.KEEP or through != rule.attributed_through:
            judged.append(Judged(rule.view.id, record, through, verdict, fold))
    return judged


@dataclass(frozen=True, slots=True)
class Drafting:
    """What drafting did: clusters found, clusters drafted from, the drafts, and the
    clusters whose drafter failed (their reasons; their news stays for the next cycle)."""

    clusters: int = 0
    used: int = 0
    drafts: list[Draft] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)
    retry_after: int | None = None


def draft(
    experiences: Sequence[Stored],
    fresh_after: int,
    embed: Embed,
    make: DraftFn,
    task: dict[str, object],
    statements: Sequence[str],
    fingerprints: frozenset[str],
    settings: CycleSettings,
    folded: set[int],
) -> Drafting:
    """Cluster the unexplained experiences and draft from the clusters with news in them.

    A cluster has news when it holds a surprise recorded since the last cycle; with the
    resonance filter off, every cluster does. A cluster whose drafter fails keeps its news:
    ``retry_after`` says how far the next cycle's "since" may advance so it is tried again.
    """
    pool = [s for s in experiences if s.case.id not in folded]
    if not settings.episodic or len(pool) < settings.cluster_min_size:
        return Drafting()
    # Identical states embed alike under any embedder: embed and cluster each state once.
    rows: dict[str, int] = {}
    firsts: list[Case] = []
    inverse: list[int] = []
    for stored in pool:
        key = json.dumps(stored.case.state, sort_keys=True, default=str)
        if key not in rows:
            rows[key] = len(firsts)
            firsts.append(stored.case)
        inverse.append(rows[key])
    groups = [
        g
        for g in cluster(embed(firsts), settings.cluster_similarity, inverse)
        if len(g) >= settings.cluster_min_size
    ]
    population = [s.case for s in pool]
    drafts: list[Draft] = []
    used = 0
    known_prints = set(fingerprints)
    known_statements = list(statements)
    failures: list[str] = []
    retry_after: int | None = None
    for group in groups:
        members = [pool[i] for i in group]
        fresh = [m.case.id for m in members if m.surprise and m.case.id > fresh_after]
        if settings.resonance and not fresh:
            continue
        used += 1
        brief = Brief(
            cluster=[m.case for m in members],
            population=population,
            task=task,
            existing_statements=known_statements,
            existing_fingerprints=frozenset(known_prints),
            limit=settings.hypotheses_per_cluster,
            min_support=settings.thresholds.promote_support,
            min_purity=settings.draft_accuracy or settings.thresholds.promote_accuracy,
        )
        try:
            made_here = make(brief)
        except DraftFailed as failed:
            failures.append(failed.reason)
            if fresh:
                first = min(fresh) - 1
                retry_after = first if retry_after is None else min(retry_after, first)
            continue
        for made in made_here:
            printed = fingerprint(made.type, made.actions, made.when, made.expect)
            if printed in known_prints:
                continue
            known_prints.add(printed)
            known_statements.append(made.statement)
            drafts.append(made)
    return Drafting(len(groups), used, drafts, failures, retry_after)
