"""Demotion on record: a principle whose last ``demote_window`` matching experiences hold
``demote_contradictions`` contradictions leaves the served tier in the write that records the
one that tips it, not at the next cycle.

Between cycles a stale principle keeps steering every decision that reads context: with the
cycle a debounce away, a robot that keeps meeting the changed physics wastes action after
action on advice the service already has the evidence to drop. The test is the cycle's window
line (``judge_principle``) on the verdicts the cycle will itself attribute: the rule's stored
window, then the stored experiences it has not been judged on yet (one newest-first pass over
at most ``PENDING_SCAN`` of them, shared by the request's principles), then the request's own,
in order. Only a contradiction in the request starts the test, so a request that agrees with
every principle it meets costs nothing here. The verdicts are on eventual outcomes as far as
the request knows them (a row blamed by a later row of the same request is a failure); a late
consequence that turns an experience stored earlier into a failure is left to the cycle,
which re-judges it.

Only the window line is applied: the record-based lines (the refutation line, the belief that
the rule is still reliable) need the attribution a cycle does. The rule's record is shortened
as any demotion shortens it (``verification.demoted``) and otherwise left to the next cycle
(the surprises ask for one), which attributes these experiences to the hypothesis it now is.
Until then it is offered as a hypothesis under test; from then on its failing window keeps it
from being promoted again, or offered, until it recovers. Pinned principles are never
demoted, and with ``verification`` off nothing is.

The write moves the rules revision, as every change to what is served does; this process
patches its snapshot with the demoted rows (``served.patched``) instead of building it again,
which at 10,000 rules is a few hundredths of a second against about half a second.
"""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from service.db.base import utcnow
from service.db.session import note_patch
from service.loop.gates import StateIndex
from service.loop.resonance import Agreement
from service.loop.rules import Observed, RuleView, consistent
from service.loop.verification import Thresholds, demoted
from service.models import Rule
from service.operations.consolidation import cycle_settings
from service.operations.rules import keep_record, record_change, record_of
from service.operations.rules import snapshot as snapshot_of
from service.repositories.experiences import ExperienceRepository
from service.repositories.rules import RuleRepository, RuleWindow
from service.repositories.spaces import SpaceHead, SpaceRepository
from service.schemas.space import SpaceConfig

# Stored experiences not yet attributed that one test reads at most (newest first); past them
# the rule's stored window stands in for the older ones.
PENDING_SCAN = 500
_PAGE = 50


def demote(
    session: Session,
    space: SpaceHead,
    config: SpaceConfig,
    tested: Sequence[Sequence[Agreement]],
) -> dict[int, list[str]]:
    """Demote the principles the request's new rows tip over (each row with the verdicts of
    the served principles that speak to it); the ids demoted, by the row that tipped each.

    Runs in the write transaction, under the space's row lock and before the rows are
    inserted: every experience another writer committed is in the window, so two writers that
    each bring a contradiction at once cannot both miss the third."""
    if not config.verification:
        return {}
    t = cycle_settings(config).thresholds
    verdicts: dict[str, list[tuple[int, bool]]] = {}
    views: dict[str, RuleView] = {}
    for row, spoken in enumerate(tested):
        for rule, ok in spoken:
            verdicts.setdefault(rule.id, []).append((row, ok))
            views[rule.id] = rule
    contradicted = [rid for rid, found in verdicts.items() if not all(ok for _, ok in found)]
    if not contradicted:
        return {}
    # Under the space's row lock the loop and operators' edits leave its rules alone: read
    # what the test needs (the window, how far each was judged), and load and lock whole rows
    # only for those it demotes.
    repository = RuleRepository(session)
    watched = repository.windows(space.id, contradicted)
    short = [w for w in watched if len(verdicts[w.id]) < t.demote_window]
    pending = _pending(session, space.id, short, views, t.demote_window) if short else {}
    tipping: dict[str, int] = {}
    for found in watched:
        window = [*found.recent, *pending.get(found.id, [])]
        tipped = _tipping_row(window, verdicts[found.id], t)
        if tipped is not None:
            tipping[found.id] = tipped
    if not tipping:
        return {}
    done: dict[int, list[str]] = {}
    changed: list[Rule] = []
    now = utcnow()
    rows = repository.locked(tipping)
    for rule_id in sorted(tipping):
        stored = rows.get(rule_id)
        if stored is None or stored.pinned or not _served_principle(stored):
            continue  # an import that does not take the space's lock changed it meanwhile
        tipped = tipping[rule_id]
        before = snapshot_of(stored)
        keep_record(stored, demoted(record_of(stored), t, config.initial_confidence))
        stored.tier, stored.status = "hypothesis", "testing"
        stored.created_episode = space.episodes_ended  # its time in working memory starts again
        stored.version += 1
        stored.updated_at = now
        record_change(session, stored, "demote", None, before, now, touch=False)
        done.setdefault(tipped, []).append(stored.id)
        changed.append(stored)
    if done:
        revision = SpaceRepository(session).touch_rules(space.id)
        # Only these rows changed: this process patches its snapshot instead of building it.
        note_patch(session, space.id, revision, changed)
    return done


def _served_principle(rule: Rule) -> bool:
    return rule.tier == "principle" and rule.status == "active"


def _pending(
    session: Session,
    space_id: int,
    rules: Sequence[RuleWindow],
    views: dict[str, RuleView],
    wanted: int,
) -> dict[str, list[bool]]:
    """Each rule's verdicts on the stored experiences newer than its attribution, oldest
    first: its newest ``wanted``, from one newest-first pass over at most ``PENDING_SCAN``
    experiences of their actions, shared by every rule of the request."""
    experiences = ExperienceRepository(session)
    after = min(rule.attributed_through for rule in rules)
    actions: set[str] = set()
    for rule in rules:
        if not views[rule.id].actions:
            actions = set()  # a rule about every action reads them all
            break
        actions |= views[rule.id].actions
    newest_first: dict[str, list[bool]] = {rule.id: [] for rule in rules}
    waiting = list(rules)
    before: int | None = None
    scanned = 0
    while waiting and scanned < PENDING_SCAN:
        page = experiences.newest_since(space_id, after, actions, before, _PAGE)
        if not page:
            break
        # Each rule meets only the experiences of the page its gates let through.
        index = StateIndex([state for _, _, state, _ in page])
        everything = range(len(page))
        for rule in waiting:
            view = views[rule.id]
            meets = everything if view.gates is None else sorted(index.passing(view.gates))
            for position in meets:  # newest first, as the page is
                eid, action_type, state, success = page[position]
                if eid <= rule.attributed_through:
                    break
                ok = consistent(view, Observed(action_type, state, success))
                if ok is not None:
                    newest_first[rule.id].append(ok)
                    if len(newest_first[rule.id]) >= wanted:
                        break
        before = page[-1][0]
        waiting = [r for r in waiting if len(newest_first[r.id]) < wanted]
        scanned += len(page)
        if len(page) < _PAGE:
            break
    return {rid: list(reversed(found)) for rid, found in newest_first.items()}


def _tipping_row(window: list[bool], mine: Sequence[tuple[int, bool]], t: Thresholds) -> int | None:
    """The first new row after which the window holds enough contradictions, if any."""
    for row, ok in mine:
        window.append(ok)
        if not ok and window[-t.demote_window :].count(False) >= t.demote_contradictions:
            return row
    return None
