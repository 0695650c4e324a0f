"""The `induction` drafter: offline, deterministic, no model.

Per action type seen in the cluster it enumerates conditions on the cluster's features (`eq`
per value, `empty`/`nonempty`/`contains` for lists, thresholds for numbers), conjunctions of
two of the most telling ones, and the most telling impure pairs narrowed by a third; it scores
each over every unfolded experience of that action (on their eventual outcomes), and keeps the
most general condition that separates the outcome: the one that matches the most attempts with
an outcome pure enough, while the attempts it does not match behave differently. A narrower
condition is drafted instead when it is a real refinement: the attempts the general one matches
and it does not are significantly less pure (the general rule "heavy boxes fail on layer 2 or
higher" at 90%, the narrow one "on layer 3 or higher" at 100%, the difference all on layer 2).
A condition that only restates one already chosen (across the clusters of a cycle, and against
the rules the space serves), or widens one to cases where it holds less often, is not drafted,
so one law seen in several clusters becomes one rule. A condition verification has refuted is
not drafted again; the search goes on among the conditions within it, judged on the attempts
folded into principles as well, where the refutation's counter-examples may lie. Verification
then decides whether a draft holds. (The conjunctions tried: `conjunctions.py`; what a
condition must show to be drafted, and how candidates rank: `separation.py`.)
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence

from service.loop.rules import fingerprint, statement_key
from service.reflection import wording
from service.reflection.base import Brief, Case, Draft, Usage
from service.reflection.candidates import Candidate, Scorer, conditions_for, features
from service.reflection.conjunctions import pairs, triples
from service.reflection.restatement import Known, as_known, overreaches, restates, within
from service.reflection.separation import (
    ALPHA,
    accepts,
    generality,
    plausibly_pure,
    right,
    worth,
)

COVERING_ROUNDS = 3
# Only the unusual outcome of an action is news: a PREFER speaks of an action that fails at
# least this often (an action that usually works succeeding tells nothing new).
NEWS = 0.5
# Served rules a candidate is compared with, per action (the most recent ones).
KNOWN_PER_ACTION = 200


def _fingerprint(action: str, candidate: Candidate) -> str:
    """The fingerprint of the rule ``_write`` makes of ``candidate``."""
    expect = "failure" if candidate.failing else "success"
    kind = wording.kind(candidate.conditions, candidate.failing)
    return fingerprint(kind, (action,), candidate.when, expect)


class InductionDrafter:
    """One instance per consolidation cycle (it caches scores for that cycle's population
    and remembers what it chose across the cycle's clusters)."""

    name = "induction"

    def __init__(self) -> None:
        self.usage = Usage()
        self._scorer = Scorer()
        self._populations: dict[tuple[int, str], tuple[Sequence[Case], list[Case]]] = {}
        self._taken: dict[tuple[int, str], list[Known]] = {}

    def _population(self, everyone: Sequence[Case], action: str) -> list[Case]:
        key = (id(everyone), action)
        known = self._populations.get(key)
        if known is None or known[0] is not everyone:
            # The source list is kept with its subset, so its id cannot be reused meanwhile.
            known = (everyone, [c for c in everyone if c.action_type == action])
            self._populations[key] = known
        return known[1]

    def draft(self, brief: Brief) -> list[Draft]:
        drafts: list[Draft] = []
        seen_prints = set(brief.existing_fingerprints)
        seen_statements = {statement_key(s) for s in brief.existing_statements}
        actions = Counter(case.action_type for case in brief.cluster)
        for action, _ in actions.most_common():
            population = self._population(brief.population, action)
            members = [c for c in brief.cluster if c.action_type == action]
            for draft in self._for_action(action, members, population, brief):
                printed = fingerprint(draft.type, draft.actions, draft.when, draft.expect)
                key = statement_key(draft.statement)
                if printed in seen_prints or key in seen_statements:
                    continue
                seen_prints.add(printed)
                seen_statements.add(key)
                drafts.append(draft)
                if len(drafts) >= brief.limit:
                    return drafts
        return drafts

    def _for_action(
        self, action: str, members: Sequence[Case], population: Sequence[Case], brief: Brief
    ) -> list[Draft]:
        if len(population) < brief.min_support:
            return []
        total = len(population)
        total_failed = sum(1 for c in population if not c.success)
        everything = Candidate((), (1 << total) - 1, total_failed)
        member_ids = self._scorer.bits(population, {c.id for c in members})
        singles = self._singles(members, population)
        # Without a condition only failure is news: an action that usually works is the default.
        tried = [(everything, ALPHA)] if total_failed * 2 > total else []
        # Every feature tried is a chance to be fooled: each must clear its share (Bonferroni,
        # by feature: the conditions on one feature, thresholds above all, are nested, not
        # independent chances).
        keys = {c.conditions[0]["key"] for c in singles}
        tried += [(c, ALPHA / max(1, len(keys))) for c in singles]
        tried_pairs = pairs(self._scorer, singles, population, total_failed, brief)
        tried += tried_pairs
        tried += triples(
            self._scorer, [c for c, _ in tried_pairs], singles, population, total_failed, brief
        )
        taken = self._taken_for(population, action, brief)
        failures = self._scorer.failures(population)
        # Covering: each outcome is searched for among the attempts that no rule predicting it
        # explains yet, so a second law is found beside the first (inserts that fail while
        # lying, once those failing while blocked are explained) instead of being measured
        # against failures that are not its own.
        # The first round looks at every attempt (it may refine a served rule), the next ones
        # at those still unexplained.
        uncovered = {True: everything.matched, False: everything.matched}
        explained = [*taken]
        chosen: list[Candidate] = []
        news = total_failed >= NEWS * total

        def refuted(candidate: Candidate) -> bool:
            return _fingerprint(action, candidate) in brief.refuted

        aside = self._population(brief.folded, action)
        aside_failures = self._scorer.failures(aside) if aside else 0

        def whole(candidate: Candidate) -> Candidate:
            """The candidate over the unfolded attempts followed by the folded ones."""
            if not aside:
                return candidate
            there = (
                self._scorer.score(candidate.conditions, aside).matched
                if candidate.conditions
                else (1 << len(aside)) - 1
            )
            failed = candidate.failed + (there & aside_failures).bit_count()
            return Candidate(candidate.conditions, candidate.matched | there << total, failed)

        def extended(general: Candidate) -> list[Candidate]:
            """A single condition narrowed by each condition on the cluster's other features,
            whether or not the pair pool kept them: a feature that tells nothing on the
            unfolded attempts (where the brick lies, once the lifts out of the board are
            folded) may be what separates the folded ones."""
            if len(general.conditions) != 1:
                return []
            key = general.conditions[0]["key"]
            return [
                self._scorer.score((*general.conditions, *single.conditions), population)
                for single in singles
                if single.conditions[0]["key"] != key
            ]

        def narrowings(
            general: Candidate, side: Sequence[Candidate], taken: Sequence[Known]
        ) -> Iterator[Candidate]:
            """For a refuted ``general``, the new conditions within it that are narrower and
            plausibly pure counting the attempts folded into principles too, best first on
            them all. The refutation's counter-examples may be among the folded attempts: on
            what the drafter sees, "pick from the table while its dependencies are unmet" may
            match just what the refuted "pick while its dependencies are unmet" does, and
            "and upright" look pure, when the folded lifts out of the board say otherwise."""
            wide = whole(general)
            ranked: list[tuple[tuple[int, float, int, str], Candidate]] = []
            for candidate in {c.key: c for c in (*side, *extended(general))}.values():
                if candidate.n < brief.min_support or candidate.failing != general.failing:
                    continue
                mine = whole(candidate)
                if mine.matched & wide.matched != mine.matched or mine.matched == wide.matched:
                    continue
                agreed = mine.failed if candidate.failing else mine.n - mine.failed
                if plausibly_pure(agreed, mine.n, brief.min_purity):
                    ranked.append((worth(mine, brief.min_purity), candidate))
            for _, candidate in sorted(ranked, key=lambda pair: pair[0]):
                if self._new(candidate, taken, population):
                    yield candidate

        for round_ in range(1 + COVERING_ROUNDS):
            found = self._found(tried, uncovered, failures, news, brief, member_ids)
            known = [*taken, *map(as_known, chosen)]
            fresh = self._select(found, known, population, brief, refuted, narrowings)
            if round_ and not fresh:
                break
            chosen = [c for c in chosen if not any(within(f, c) for f in fresh)] + fresh
            explained += map(as_known, fresh)
            for other in explained:
                uncovered[other.failing] &= ~other.matched
        chosen = sorted(chosen, key=generality)[: brief.limit]
        drafts = []
        for candidate in chosen:
            # Its base: the attempts outside its condition that no other rule explains.
            others = [o for o in explained if o.failing == candidate.failing]
            rest = everything.matched & ~candidate.matched
            for other in others:
                if other.matched != candidate.matched:
                    rest &= ~other.matched
            base = (rest.bit_count(), (rest & failures).bit_count())
            drafts.append(self._write(action, candidate, total, total_failed, base))
        taken.extend(map(as_known, chosen))
        return drafts

    def _found(
        self,
        tried: Sequence[tuple[Candidate, float]],
        uncovered: dict[bool, int],
        failures: int,
        news: bool,
        brief: Brief,
        member_ids: int,
    ) -> list[Candidate]:
        """The candidates that separate the outcome among the attempts still unexplained and
        are pure enough over the whole population."""
        found: list[Candidate] = []
        for failing, rest in uncovered.items():
            n, failed = rest.bit_count(), (rest & failures).bit_count()
            if n < brief.min_support or (not failing and not news):
                continue  # success is no news for an action that usually works
            for candidate, alpha in tried:
                if candidate.failing != failing:
                    continue
                if not plausibly_pure(right(candidate), candidate.n, brief.min_purity):
                    continue
                if not candidate.matched & member_ids & rest:
                    continue
                inside = candidate.matched & rest
                narrowed = Candidate(candidate.conditions, inside, (inside & failures).bit_count())
                if narrowed.failing == failing and accepts(narrowed, n, failed, brief, alpha):
                    found.append(candidate)
        return found

    def _select(
        self,
        found: list[Candidate],
        taken: Sequence[Known],
        population: Sequence[Case],
        brief: Brief,
        refuted: Callable[[Candidate], bool],
        narrowings: Callable[
            [Candidate, Sequence[Candidate], Sequence[Known]], Iterator[Candidate]
        ],
    ) -> list[Candidate]:
        """For each outcome, the most general candidate that restates and over-widens no rule
        already chosen or served; or, where a narrower candidate is a real refinement of it
        (so the general one is impure), the most general such refinement in its place. One
        per outcome and round: the next round looks among what it leaves unexplained.

        A candidate that verification has already refuted is not offered again, and the
        search goes on among the conditions within it: the general one was found impure on
        evidence the drafter may no longer see (attempts since folded into other principles,
        or collected), so a narrower condition pure on what it sees now is worth a test,
        if it is narrower and pure counting the folded attempts too (``narrowings``).
        """
        chosen: list[Candidate] = []
        ordered = sorted(found, key=lambda c: worth(c, brief.min_purity))
        for failing in (True, False):
            side = [c for c in ordered if c.failing == failing]
            best = next((c for c in side if self._new(c, taken, population)), None)
            while best is not None:
                general = best
                spent = refuted(general)
                if spent:
                    best = next(narrowings(general, side, taken), None)
                else:
                    best = next(
                        (c for c in side if self._refines(c, general, taken, population)), None
                    )
                if best is None and not spent:
                    chosen.append(general)
        return chosen

    def _refines(
        self,
        candidate: Candidate,
        general: Candidate,
        taken: Sequence[Known],
        population: Sequence[Case],
    ) -> bool:
        """Whether ``candidate`` is new, matches a proper subset of ``general``'s cases with
        the same prediction, and says something ``general`` does not."""
        return (
            candidate is not general
            and within(candidate, general)
            and candidate.matched != general.matched
            and self._new(candidate, taken, population)
            and not restates(candidate, as_known(general), self._scorer.failures(population))
        )

    def _new(
        self, candidate: Candidate, taken: Sequence[Known], population: Sequence[Case]
    ) -> bool:
        failures = self._scorer.failures(population)
        return not any(
            restates(candidate, other, failures) or overreaches(candidate, other, failures)
            for other in taken
        )

    def _singles(self, members: Sequence[Case], population: Sequence[Case]) -> list[Candidate]:
        found: list[Candidate] = []
        for key, values in features(members).items():
            numeric = any(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
            column = self._scorer.column(population, key) if numeric else None
            for condition in conditions_for(key, values, column):
                found.append(self._scorer.score((condition,), population))
        return list({c.key: c for c in found}.values())

    def _taken_for(self, population: Sequence[Case], action: str, brief: Brief) -> list[Known]:
        """What this cycle chose so far for this action, seeded with the served rules."""
        key = (id(population), action)
        taken = self._taken.get(key)
        if taken is None:
            taken = []
            failures = self._scorer.failures(population)
            known = [k for k in brief.known if not k.actions or action in k.actions]
            for rule in known[-KNOWN_PER_ACTION:]:
                if rule.expect is None:
                    continue
                matched = self._scorer.predicate(population, rule.when)
                n = matched.bit_count()
                if not n:
                    continue
                failed = (matched & failures).bit_count()
                failing = rule.expect == "failure"
                taken.append(Known(matched, failing, n, n - failed if failing else failed))
            self._taken[key] = taken
        return taken

    @staticmethod
    def _write(
        action: str,
        candidate: Candidate,
        total: int,
        total_failed: int,
        base: tuple[int, int] | None = None,
    ) -> Draft:
        """``base``: (attempts, failures) outside the condition that it is to be measured
        against (default: every attempt outside it)."""
        n, failing = candidate.n, candidate.failing
        agreed = candidate.failed if failing else n - candidate.failed
        rest = total - n
        rest_failed = total_failed - candidate.failed
        base_n, base_failed = base if base is not None else (rest, rest_failed)
        outside_agreed = base_failed if failing else base_n - base_failed
        conditions: Sequence[Mapping[str, object]] = candidate.conditions
        return Draft(
            type=wording.kind(conditions, failing),
            statement=wording.statement(action, conditions, failing),
            actions=(action,),
            when=candidate.when,
            expect="failure" if failing else "success",
            trigger_conditions=" and ".join(wording.describe(c) for c in conditions) or "always",
            evidence=wording.evidence(action, n, agreed, failing, rest, rest_failed),
            seen=(agreed, n),
            outside=(outside_agreed, base_n - outside_agreed),
        )
