"""One consolidation cycle over plain data: attribute, judge, fold, cluster, draft.

The caller fetches rules and experiences and stores what comes back; nothing here touches a
database, so every rule of the loop can be tested with a handful of values.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service.loop.attribution import (
    RELIABILITY_MEMORY,
    Record,
    Rejudged,
    Round,
    attribute,
    rejudged,
)
from service.loop.clustering import Similarities, cluster
from service.loop.gates import StateIndex
from service.loop.rules import (
    Observed,
    RuleView,
    consistent,
    fingerprint,
    index_key,
    state_text,
)
from service.loop.verification import (
    Thresholds,
    Verdict,
    demoted,
    judge_hypothesis,
    judge_principle,
)
from service.reflection.base import Brief, Case, Draft, DraftFailed, Known


@dataclass(frozen=True, slots=True)
class CycleSettings:
    thresholds: Thresholds = field(default_factory=Thresholds)
    cluster_min_size: int = 2
    cluster_similarity: float = 0.6
    hypotheses_per_cluster: int = 2
    draft_accuracy: float | None = None  # None: drafts need the purity promotion needs
    initial_confidence: float = 0.5
    hypothesis_ttl_episodes: int = 100
    reliability_memory: int = RELIABILITY_MEMORY
    resonance: bool = True
    verification: bool = True
    folding: bool = True
    episodic: bool = True

    @property
    def paper_update(self) -> bool:
        return self.thresholds.test == "wilson"


@dataclass(frozen=True, slots=True)
class Held:
    """A rule as the cycle sees it. It has been judged on the experiences with ids in
    (attributed_from, attributed_through]."""

    view: RuleView
    record: Record
    attributed_through: int
    pinned: bool
    created_episode: int
    attributed_from: int = 0


@dataclass(frozen=True, slots=True)
class Stored:
    """An experience as the cycle sees it; ``case.success`` is its eventual outcome.
    ``rejudge``: it was a success when earlier cycles judged it, and a consequence has since
    failed."""

    case: Case
    surprise: bool
    rejudge: bool = False
    episode: int = 0  # the space's episode clock when it was recorded


@dataclass(frozen=True, slots=True)
class Judged:
    id: str
    record: Record
    attributed_through: int
    verdict: Verdict
    fold: tuple[int, ...] = ()
    tried_episode: int | None = None  # when its action was last taken in its condition


Embed = Callable[[Sequence[Case]], NDArray[np.float32]]
DraftFn = Callable[[Brief], list[Draft]]


class _Tally:
    """Cases by action type in id order, with a running count of failures: how many of an
    action's cases, and how many failed, came after a given id."""

    def __init__(self, cases: Sequence[Case]) -> None:
        self._ids: dict[str | None, list[int]] = {}
        self._failed: dict[str | None, list[int]] = {}
        groups: dict[str | None, list[Case]] = {None: list(cases)}
        for case in cases:
            groups.setdefault(case.action_type, []).append(case)
        for action, members in groups.items():
            ordered = sorted(members, key=lambda case: case.id)
            self._ids[action] = [case.id for case in ordered]
            running = [0]
            for case in ordered:
                running.append(running[-1] + (not case.success))
            self._failed[action] = running

    def after(self, actions: Collection[str], through: int) -> tuple[int, int]:
        """(cases, failures) of these actions (of any, if none is named) newer than
        ``through``."""
        attempts = failures = 0
        for action in actions or (None,):
            ids = self._ids.get(action, [])
            start = bisect_right(ids, through)
            attempts += len(ids) - start
            running = self._failed.get(action, [0])
            failures += running[-1] - running[start]
        return attempts, failures


class _Matcher:
    """Some experiences by action type, by (key, value) and by gate, so each rule only
    looks at those that could match it. Positions are those of the whole list."""

    def __init__(self, experiences: Sequence[Stored], positions: Sequence[int]) -> None:
        self.positions = positions
        self.by_action: dict[str, list[int]] = {}
        self.by_value: dict[tuple[str, tuple[str, Any]], set[int]] = {}
        for n in positions:
            case = experiences[n].case
            self.by_action.setdefault(case.action_type, []).append(n)
            for key, value in case.state.items():
                indexed = index_key(value)
                if indexed is not None:
                    self.by_value.setdefault((key, indexed), set()).add(n)
        self._gated = StateIndex([experiences[n].case.state for n in positions])

    def candidates(self, rule: RuleView) -> list[int]:
        if rule.actions:
            pool = [n for action in rule.actions for n in self.by_action.get(action, ())]
        else:
            pool = list(self.positions)
        for key, value in rule.requires:
            having = self.by_value.get((key, value), set())
            pool = [n for n in pool if n in having]
            if not pool:
                break
        if rule.gates and not rule.requires and pool:
            passing = {self.positions[i] for i in self._gated.passing(rule.gates)}
            pool = [n for n in pool if n in passing]
        return sorted(pool)


class _Index:
    """The experiences of a cycle: by id; per action the ids in order with a running count
    of failures, for what a rule's action did outside its condition; and a matcher over
    the experiences newer than each point rules were judged through (rules judged in the
    same cycle share one), so a cycle's cost grows with its new experiences, not with all
    those kept."""

    def __init__(self, experiences: Sequence[Stored]) -> None:
        self.experiences = experiences
        self._position = {s.case.id: n for n, s in enumerate(experiences)}
        self._order = sorted(range(len(experiences)), key=lambda n: experiences[n].case.id)
        self._ids = [experiences[n].case.id for n in self._order]
        self._matchers: dict[int, _Matcher] = {}
        self.tally = _Tally([s.case for s in experiences])

    def case(self, experience_id: int) -> Case:
        return self.experiences[self._position[experience_id]].case

    def candidates(self, rule: RuleView, through: int) -> list[int]:
        """Positions of the experiences newer than ``through`` that could match the rule."""
        start = bisect_right(self._ids, through)
        matcher = self._matchers.get(start)
        if matcher is None:
            matcher = self._matchers[start] = _Matcher(self.experiences, self._order[start:])
        return matcher.candidates(rule)


def _predicted(rule: RuleView) -> str | None:
    """The one outcome a rule predicts wherever it speaks (None for COMPARE rules)."""
    return None if rule.arms else rule.expect


def _verdicts(rule: Held, index: _Index) -> list[tuple[int, bool]]:
    """(id, consistent) for the new experiences the rule predicts something about."""
    verdicts: list[tuple[int, bool]] = []
    for n in index.candidates(rule.view, rule.attributed_through):
        case = index.experiences[n].case
        ok = consistent(rule.view, Observed(case.action_type, case.state, case.success))
        if ok is not None:
            verdicts.append((case.id, ok))
    verdicts.sort()
    return verdicts


def _round(
    rule: Held,
    index: _Index,
    verdicts: list[tuple[int, bool]],
    explained: Mapping[str, _Explained],
) -> Round:
    """A rule's verdicts; its action's outcomes outside its condition, the base rate it is
    tested against; and its verdicts on the cases no other principle explains. The test of
    whether its condition matters compares those with the base rate left when the cases
    other principles explain are set aside on both sides: "insert fails while lying" is
    measured on inserts that were not blocked, inside the condition and out."""
    predicted = _predicted(rule.view)
    if predicted is None:
        return Round(verdicts)
    known = explained[predicted]
    through = rule.attributed_through
    cases = {case.id: case for case in (index.case(eid) for eid, _ in verdicts)}
    attempts, failures = index.tally.after(rule.view.actions, through)
    attempts -= len(verdicts)
    failures -= sum(1 for case in cases.values() if not case.success)
    # Set aside the explained cases outside the condition. A case only this rule explains
    # is one of its own verdicts, so those are the explained cases minus its verdicts'.
    aside, aside_failed = known.tally.after(rule.view.actions, through)
    for eid, case in cases.items():
        if eid in known.by:
            aside -= 1
            aside_failed -= not case.success
    attempts -= aside
    failures -= aside_failed
    alone = [ok for eid, ok in verdicts if not known.by.get(eid, set()) - {rule.view.id}]
    mine = (sum(alone), len(alone) - sum(alone))
    if predicted == "failure":
        return Round(verdicts, (failures, attempts - failures), mine)
    return Round(verdicts, (attempts - failures, failures), mine)


@dataclass(frozen=True, slots=True)
class _Explained:
    """The new experiences principles predict one outcome for: which principles do, by
    experience id, and the experiences tallied by action."""

    by: dict[int, set[str]]
    tally: _Tally


def _explained(
    held: Sequence[Held], verdicts: Mapping[str, list[tuple[int, bool]]], index: _Index
) -> dict[str, _Explained]:
    """For each outcome, the new experiences some principle predicts it for, and which."""
    found: dict[str, dict[int, set[str]]] = {"failure": {}, "success": {}}
    for rule in held:
        predicted = _predicted(rule.view)
        if rule.view.tier != "principle" or predicted is None:
            continue
        for eid, _ in verdicts[rule.view.id]:
            found[predicted].setdefault(eid, set()).add(rule.view.id)
    return {
        outcome: _Explained(by, _Tally([index.case(eid) for eid in by]))
        for outcome, by in found.items()
    }


def _rejudged(rule: Held, flipped: Sequence[Case]) -> list[Rejudged]:
    """What changes for a rule that was judged on experiences that have since turned out to
    fail: each was a success when the rule saw it."""
    changes: list[Rejudged] = []
    predicted = _predicted(rule.view)
    for case in flipped:
        if not (rule.attributed_from < case.id <= rule.attributed_through):
            continue
        if rule.view.actions and case.action_type not in rule.view.actions:
            continue
        before = consistent(rule.view, Observed(case.action_type, case.state, True))
        if before is not None:
            changes.append(Rejudged(case.id, True, before, not before))
        elif predicted is not None:
            changes.append(Rejudged(case.id, False, predicted == "success", predicted == "failure"))
    return changes


def judge(
    held: Sequence[Held], experiences: Sequence[Stored], episode: int, settings: CycleSettings
) -> list[Judged]:
    """Attribute every new matching experience to each rule (on eventual outcomes, taking
    back what consequences have overturned since), then decide its tier."""
    t = settings.thresholds
    judged: list[Judged] = []
    newest = max((s.case.id for s in experiences), default=0)
    index = _Index(experiences)
    flipped = [s.case for s in experiences if s.rejudge]
    episodes = {s.case.id: s.episode for s in experiences}
    verdicts = {rule.view.id: _verdicts(rule, index) for rule in held}
    explained = _explained(held, verdicts, index)
    for rule in held:
        new = _round(rule, index, verdicts[rule.view.id], explained)
        changes = _rejudged(rule, flipped) if flipped else []
        record = rejudged(rule.record, changes, settings.paper_update)
        record = attribute(
            record, new, t.demote_window, settings.reliability_memory, settings.paper_update
        )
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
            agreeing = tuple(eid for eid, ok in new.verdicts if ok)
            if verdict is Verdict.PROMOTE:
                fold = tuple(dict.fromkeys((*record.evidence, *agreeing)))
            elif rule.view.tier == "principle" and verdict is Verdict.KEEP:
                fold = agreeing
        tried = max((episodes[eid] for eid, _ in new.verdicts), default=None)
        if (
            record != rule.record
            or verdict is not Verdict.KEEP
            or through != rule.attributed_through
        ):
            judged.append(Judged(rule.view.id, record, through, verdict, fold, tried))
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


def _with_strays(
    groups: Sequence[Sequence[int]], pool: Sequence[Stored], min_size: int
) -> list[list[int]]:
    """The clusters big enough to reflect on, and the experiences no such cluster took,
    grouped by their action. States with many features that vary independently rarely land
    near each other, and a law seen only in strays would otherwise never be drafted."""
    kept = [list(g) for g in groups if len(g) >= min_size]
    taken = {i for g in kept for i in g}
    strays: dict[str, list[int]] = {}
    for i, stored in enumerate(pool):
        if i not in taken:
            strays.setdefault(stored.case.action_type, []).append(i)
    return kept + [g for g in strays.values() if len(g) >= min_size]


def _draft_support(settings: CycleSettings) -> int:
    """A draft needs only a cluster's worth of matching attempts (two by default): it is a
    guess, and only what comes after it counts toward its promotion."""
    return min(settings.thresholds.promote_support, max(2, settings.cluster_min_size))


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
    known: Sequence[Known] = (),
    refuted: frozenset[str] = frozenset(),
    kept: Similarities | None = None,
    aside: Sequence[Case] = (),
) -> Drafting:
    """Cluster the unexplained experiences and draft from the clusters with news in them.

    A cluster has news when it holds a surprise recorded since the last cycle; with the
    resonance filter off, every cluster does. A cluster whose drafter fails keeps its news:
    ``retry_after`` says how far the next cycle's "since" may advance so it is tried again.
    ``kept``: the similarities of states earlier cycles clustered (only for vectors that are
    a function of their state alone). ``aside``: experiences folded in earlier cycles, for
    the drafter to check conditions within refuted ones against (with those ``folded`` now).
    """
    pool = [s for s in experiences if s.case.id not in folded]
    if not settings.episodic or len(pool) < settings.cluster_min_size:
        return Drafting()
    # Identical states embed alike under any embedder: embed and cluster each state once.
    rows: dict[str, int] = {}
    firsts: list[Case] = []
    inverse: list[int] = []
    for stored in pool:
        key = state_text(stored.case.state)
        if key not in rows:
            rows[key] = len(firsts)
            firsts.append(stored.case)
        inverse.append(rows[key])
    groups = _with_strays(
        cluster(embed(firsts), settings.cluster_similarity, inverse, list(rows), kept),
        pool,
        settings.cluster_min_size,
    )
    population = [s.case for s in pool]
    if refuted:
        aside = [*aside, *(s.case for s in experiences if s.case.id in folded)]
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
            min_support=_draft_support(settings),
            min_purity=settings.draft_accuracy or settings.thresholds.promote_accuracy,
            known=known,
            refuted=refuted,
            folded=aside,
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
