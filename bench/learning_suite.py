"""The learning suite: how fast and how exactly the loop learns generated hidden laws.

    python -m bench.learning_suite [--tasks 200] [--seed 0] [--rows default,old-gate]
        [--dense-episodes 20] [--sparse-episodes 80] [--workers 1]
        [--out bench/results/learning_suite.json] [--plot bench/results/learning_suite.png]
        [--details tasks.json]

Each row is a configuration of the loop (a space's ``config``): a built-in name, or
``name={"promote_evidence_z": 1.0}``. For every task (bench/synthetic_tasks.py) and row, a
fresh space on a real service (loopback, temporary SQLite, no background scheduler) gets one
episode at a time: its experiences in one batch, the episode's end, one consolidation cycle,
then a read of the active principles and the hypotheses under test. Every row sees the same
episodes. With ``--workers N`` each of N processes runs its own service and takes the next
task when it is done with one.

A law is *learned* at the first episode after which an active principle states it (see
``TaskTruth.captures``: the law's action and outcome, a condition matching at least 90% of
the states where the law's condition holds, true reliability at least 0.85). Observations to
learn: the relevant observations (the law's action taken while its condition holds) recorded
up to and including that episode. A false principle is one whose true reliability is below
0.85, counted once per task among every principle seen during the run, and again among those
served at the end. Confidence error: |confidence - true reliability| over the rules served at
the end.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import suppress
from dataclasses import dataclass
from queue import Empty
from typing import Any, Final

import httpx
from physmem_client.predicates import canonical

from bench._server import save_results, service
from bench.rule_truth import TaskTruth
from bench.suite_report import false_principles, plot, summarise, table
from bench.synthetic_tasks import Task, generate

# The promotion gate as it was before the verification rewrite, kept as a row to measure the
# rewrite against. Today it is the default; the rewrite pins the old gate's config here.
OLD_GATE: Final[dict[str, Any]] = {"promotion_test": "wilson", "promote_evidence_z": 1.64}
ROWS: Final[dict[str, dict[str, Any]]] = {"default": {}, "old-gate": OLD_GATE}
RELIABLE: Final = 0.85  # promote_accuracy's default: what a principle must be right about
COVERS: Final = 0.9

Progress = Callable[[int], None]


@dataclass(frozen=True, slots=True)
class Row:
    name: str
    config: dict[str, Any]


def parse_rows(text: str) -> list[Row]:
    """``default,old-gate,fast={"promote_evidence_z": 0.5}``: names split on commas outside
    the JSON."""
    rows: list[Row] = []
    for part in _split(text):
        name, sep, config = part.partition("=")
        if sep:
            parsed = json.loads(config)
            if not isinstance(parsed, dict):
                raise argparse.ArgumentTypeError(f"row {name}: the config must be an object")
            rows.append(Row(name.strip(), parsed))
        elif part in ROWS:
            rows.append(Row(part, dict(ROWS[part])))
        else:
            raise argparse.ArgumentTypeError(f"unknown row {part!r}; built-in: {sorted(ROWS)}")
    if len({r.name for r in rows}) != len(rows):
        raise argparse.ArgumentTypeError("row names must differ")
    return rows


def _split(text: str) -> Iterator[str]:
    depth, start = 0, 0
    for index, char in enumerate(text):
        depth += {"{": 1, "[": 1, "}": -1, "]": -1}.get(char, 0)
        if char == "," and depth == 0:
            yield text[start:index].strip()
            start = index + 1
    if text[start:].strip():
        yield text[start:].strip()


def _rules(http: httpx.Client, space: str, tier: str, status: str) -> list[dict[str, Any]]:
    items: list[dict[str, Any]] = []
    params: dict[str, Any] = {"status": status, "limit": 500}
    while True:
        page = http.get(f"/v1/spaces/{space}/{tier}", params=params)
        page.raise_for_status()
        body = page.json()
        items += body["items"]
        if not body["next_cursor"]:
            return items
        params["cursor"] = body["next_cursor"]


def _key(rule: dict[str, Any]) -> str:
    return json.dumps([sorted(rule["actions"]), rule["expect"], canonical(rule["when"])])


def run_task(
    http: httpx.Client,
    task: Task,
    truth: TaskTruth,
    row: Row,
    episodes: int,
    space: str,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Play ``episodes`` of ``task`` into a fresh space configured as ``row``; what it learned."""
    started = time.perf_counter()
    http.post(
        "/v1/spaces",
        json={
            "name": space,
            "task": {"name": task.name, "actions": list(task.actions)},
            "config": row.config,
        },
    ).raise_for_status()
    laws: list[dict[str, Any]] = [
        {
            "type": law.type,
            "action": law.action,
            "when": law.when,
            "first_sight": None,
            "drafted_at": None,
            "learned_at": None,
            "observations": None,
            "relevant": 0,
        }
        for law in task.laws
    ]
    seen: dict[str, dict[str, Any]] = {}
    principles: list[dict[str, Any]] = []
    hypotheses: list[dict[str, Any]] = []
    for number in range(1, episodes + 1):
        steps = task.episode(number)
        http.post(
            f"/v1/spaces/{space}/experiences",
            json={
                "experiences": [
                    {
                        "client_id": f"e{number}-s{i}",
                        "episode": str(number),
                        "step": i,
                        "action": {"type": step.action, "text": step.action},
                        "outcome": {"success": step.success},
                        "symbolic_state": step.state,
                    }
                    for i, step in enumerate(steps)
                ]
            },
        ).raise_for_status()
        http.post(
            f"/v1/spaces/{space}/episodes/{number}/end",
            json={"success": all(s.success for s in steps)},
        ).raise_for_status()
        http.post(f"/v1/spaces/{space}/consolidate").raise_for_status()
        principles = _rules(http, space, "principles", "active")
        hypotheses = _rules(http, space, "hypotheses", "testing")
        for rule in principles:
            seen.setdefault(_key(rule), rule)
        for n, (law, holds) in enumerate(zip(laws, task.matchers, strict=True)):
            relevant = sum(1 for s in steps if s.action == law["action"] and holds(s.state))
            law["relevant"] += relevant
            if relevant and law["first_sight"] is None:
                law["first_sight"] = number
            if law["learned_at"] is None and any(
                truth.captures(r, n, RELIABLE, COVERS) for r in principles
            ):
                law["learned_at"], law["observations"] = number, law["relevant"]
            if law["drafted_at"] is None and (
                law["learned_at"] is not None
                or any(truth.captures(r, n, RELIABLE, COVERS) for r in hypotheses)
            ):
                law["drafted_at"] = number
        if progress is not None:
            progress(1)
    for n, law in enumerate(laws):
        law["held_at_end"] = any(truth.captures(r, n, RELIABLE, COVERS) for r in principles)
    http.delete(f"/v1/spaces/{space}").raise_for_status()
    return {
        "task": task.index,
        "row": row.name,
        "shape": task.shape,
        "cell": task.cell,
        "dense": task.dense,
        "episodes": episodes,
        "laws": laws,
        "false_ever": _false(truth, list(seen.values())),
        "false_end": _false(truth, principles),
        "principle_errors": _errors(truth, principles),
        "hypothesis_errors": _errors(truth, hypotheses),
        "seconds": round(time.perf_counter() - started, 2),
    }


def _false(truth: TaskTruth, rules: list[dict[str, Any]]) -> list[dict[str, Any]]:
    found = []
    for rule in rules:
        reliability = truth.reliability(rule)
        if reliability is not None and reliability < RELIABLE:
            found.append(
                {
                    "actions": rule["actions"],
                    "expect": rule["expect"],
                    "when": rule["when"],
                    "reliability": round(reliability, 3),
                    "confidence": rule["confidence"],
                }
            )
    return found


def _errors(truth: TaskTruth, rules: list[dict[str, Any]]) -> list[float]:
    errors = []
    for rule in rules:
        reliability = truth.reliability(rule)
        if reliability is not None:
            errors.append(round(abs(rule["confidence"] - reliability), 4))
    return errors


def run_tasks(
    indices: Iterable[int],
    count: int,
    seed: int,
    rows: list[Row],
    dense_episodes: int,
    sparse_episodes: int,
    progress: Progress | None = None,
) -> list[dict[str, Any]]:
    """Every row on the tasks ``indices`` of the suite (``count``, ``seed``), on one service."""
    tasks = generate(count, seed)
    results = []
    with (
        service(env={"PHYSMEM_SCHEDULER": "false"}) as (url, key, _),
        httpx.Client(base_url=url, headers={"Authorization": f"Bearer {key}"}, timeout=300) as http,
    ):
        for index in indices:
            task = tasks[index]
            truth = TaskTruth(task)
            episodes = dense_episodes if task.dense else sparse_episodes
            for n, row in enumerate(rows):
                space = f"t{index}-r{n}"
                results.append(run_task(http, task, truth, row, episodes, space, progress))
    return results


def _drain(todo: Any) -> Iterator[int]:
    while True:
        try:
            yield todo.get_nowait()
        except Empty:
            return


def _worker(
    todo: Any,
    done: Any,
    count: int,
    seed: int,
    rows: list[Row],
    dense_episodes: int,
    sparse_episodes: int,
) -> list[dict[str, Any]]:
    return run_tasks(_drain(todo), count, seed, rows, dense_episodes, sparse_episodes, done.put)


def run(
    count: int,
    seed: int,
    rows: list[Row],
    dense_episodes: int,
    sparse_episodes: int,
    workers: int = 1,
    show: bool = True,
) -> list[dict[str, Any]]:
    from tqdm import tqdm

    tasks = generate(count, seed)
    length = {t.index: dense_episodes if t.dense else sparse_episodes for t in tasks}
    bar = tqdm(total=sum(length.values()) * len(rows), unit="episode", disable=not show)
    arguments = (count, seed, rows, dense_episodes, sparse_episodes)
    with bar:
        if workers <= 1:
            return run_tasks(range(count), *arguments, progress=bar.update)
        context = multiprocessing.get_context("spawn")
        with (
            context.Manager() as manager,
            ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool,
        ):
            # Workers take the next task when they finish one, longest first, so they end
            # together.
            todo, done = manager.Queue(), manager.Queue()
            for index in sorted(length, key=lambda i: (-length[i], i)):
                todo.put(index)
            futures: list[Future[list[dict[str, Any]]]] = [
                pool.submit(_worker, todo, done, *arguments) for _ in range(workers)
            ]
            while not all(f.done() for f in futures) or not done.empty():
                with suppress(Empty):
                    bar.update(done.get(timeout=0.2))
            results = [r for f in futures for r in f.result()]
    order = [row.name for row in rows]
    results.sort(key=lambda r: (r["task"], order.index(r["row"])))
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rows", type=parse_rows, default="default,old-gate")
    parser.add_argument("--dense-episodes", type=int, default=20)
    parser.add_argument("--sparse-episodes", type=int, default=80)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", default="bench/results/learning_suite.json")
    parser.add_argument("--plot", default="bench/results/learning_suite.png")
    parser.add_argument("--details", help="also write every task's record (JSON) here")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    results = run(
        args.tasks,
        args.seed,
        args.rows,
        args.dense_episodes,
        args.sparse_episodes,
        args.workers,
        not args.no_progress,
    )
    wall = time.perf_counter() - started
    summary = summarise(results, [r.name for r in args.rows], args.dense_episodes)
    document = {
        "command": " ".join(["python -m bench.learning_suite", *(argv or sys.argv[1:])]),
        "tasks": args.tasks,
        "seed": args.seed,
        "rows": {r.name: r.config for r in args.rows},
        "dense_episodes": args.dense_episodes,
        "sparse_episodes": args.sparse_episodes,
        "workers": args.workers,
        "wall_seconds": round(wall, 1),
        "summary": summary,
        "false_principles": false_principles(results),
    }
    save_results(args.out, document)
    if args.details:
        save_results(args.details, results)
    print(table(summary))
    print(f"wall time: {wall:.0f} s")
    if args.plot:
        plot(summary, args.plot)
        print(f"plot: {args.plot}")
    print(f"results: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
