"""The fault and bad-input matrix: what a real server answers to broken input and to faults.

    python -m bench.fault_matrix [--backend sqlite|postgres|both] [--fuzz 600] [--seed 1]

For each backend it starts `physmem serve` on a new database, sends every case of
bench/fault_cases.py once (fixed cases, then ``--fuzz`` valid bodies with nasty fields), then
reads everything back (every page of experiences, a full export, stats, a consolidation, a
context read) to show that nothing stored poisons a later read. Then the faults: concurrent
retries of one client_id, eight writers of one image, two PATCHes with one ETag, and the
database going away under writers (PostgreSQL: its connections terminated again and again;
SQLite: another process holding the write lock past the busy timeout). Counts cases, answers
outside the allowed set, 5xx answers and acknowledged writes that are not stored.
Writes bench/results/reliability-matrix.json.
"""

from __future__ import annotations

import argparse
import sqlite3
import tempfile
import threading
import time
from collections import Counter
from contextlib import AbstractContextManager, nullcontext
from functools import partial
from pathlib import Path
from typing import Any

import httpx
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url

from bench._faults import fresh_postgres
from bench._server import save_results, service
from bench.fault_cases import Case, fixed_cases, fuzz_cases, step

ENV = {
    "PHYSMEM_SCHEDULER": "false",
    "PHYSMEM_REFLECTION_BASE_URLS": '["http://127.0.0.1:9/v1"]',
    "PHYSMEM_AUTH_FAILURE_BURST": "1000000",
}


def _prepare(client: httpx.Client) -> dict[str, str]:
    for name in ("lab", "other"):
        client.post("/v1/spaces", json={"name": name, "task": {"name": name}}).raise_for_status()
    rule = client.post(
        "/v1/spaces/lab/principles", json={"type": "AVOID", "statement": "r", "actions": ["put"]}
    ).json()["id"]
    client.post(
        "/v1/spaces/lab/principles",
        json={"type": "AVOID", "statement": "again", "actions": ["pick"]},
    ).raise_for_status()
    client.post("/v1/spaces/lab/experiences", json=step(client_id="fixed-1")).raise_for_status()
    keys = {
        role: client.post("/v1/keys", json={"role": role, "spaces": ["lab"]}).json()["key"]
        for role in ("robot", "planner")
    }
    return {"rule": rule, **keys}


def _send(client: httpx.Client, case: Case, known: dict[str, str], admin: str) -> int:
    headers = dict(case.headers)
    if "{rule}" in headers.get("If-Match", ""):
        headers["If-Match"] = headers["If-Match"].replace("{rule}", known["rule"])
    key = {"admin": admin, "robot": known["robot"], "planner": known["planner"]}.get(case.key)
    if key is not None:
        headers["Authorization"] = f"Bearer {key}"
    elif case.key != "none":
        headers["Authorization"] = case.key
    if case.content is not None:
        headers.setdefault("content-type", "application/json")
    try:
        answer = client.request(
            case.method,
            case.path.replace("{rule}", known["rule"]),
            json=case.json,
            content=case.content,
            params=case.params or None,
            headers=headers,
        )
    except httpx.HTTPError:
        return 0  # no answer at all
    return answer.status_code


def _status(client: httpx.Client, method: str, path: str, **kwargs: Any) -> httpx.Response | int:
    """The answer, or 0 when none came (the server dropped the connection or died)."""
    try:
        return client.request(method, path, **kwargs)
    except httpx.HTTPError:
        return 0


def _code(answer: httpx.Response | int) -> int:
    return answer if isinstance(answer, int) else answer.status_code


def _reads_afterwards(client: httpx.Client) -> dict[str, int]:
    """Every read that would touch what the cases stored."""
    statuses: dict[str, int] = {}
    cursor = None
    while True:
        params = {"limit": 500, **({"cursor": cursor} if cursor else {})}
        page = _status(client, "GET", "/v1/spaces/lab/experiences", params=params)
        statuses["experiences, every page"] = _code(page)
        if isinstance(page, int) or page.status_code != 200:
            break
        if (cursor := page.json()["next_cursor"]) is None:
            break
    for name, method, path in (
        ("hypotheses", "GET", "/v1/spaces/lab/hypotheses"),
        ("principles", "GET", "/v1/spaces/lab/principles"),
        ("full export", "GET", "/v1/spaces/lab/export?full=true"),
        ("stats", "GET", "/v1/spaces/lab/stats"),
        ("consolidation", "POST", "/v1/spaces/lab/consolidate"),
        ("context", "GET", "/v1/spaces/lab/context?action_type=insert&state=%7B%22slot%22%3A1%7D"),
        ("space", "GET", "/v1/spaces/lab"),
        ("metrics", "GET", "/metrics"),
    ):
        statuses[name] = _code(_status(client, method, path))
    return statuses


def _all_client_ids(client: httpx.Client, space: str) -> list[str]:
    found: list[str] = []
    cursor = None
    while True:
        params: dict[str, Any] = {"limit": 500, **({"cursor": cursor} if cursor else {})}
        page = client.get(f"/v1/spaces/{space}/experiences", params=params).json()
        found += [e["client_id"] for e in page["items"]]
        if (cursor := page["next_cursor"]) is None:
            return found


def _threads(count: int, work: Any) -> None:
    threads = [threading.Thread(target=work, args=(n,)) for n in range(count)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(120)


def _duplicate_retries(base: str, headers: dict[str, str]) -> dict[str, Any]:
    """Eight clients send the same 50 experiences (same client_ids) at once."""
    answers: Counter[int] = Counter()
    items = [step(client_id=f"dup-{n}", step=n) for n in range(50)]

    def work(_: int) -> None:
        with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
            for item in items:
                answers[client.post("/v1/spaces/other/experiences", json=item).status_code] += 1

    _threads(8, work)
    with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
        stored = [c for c in _all_client_ids(client, "other") if c.startswith("dup-")]
    return {
        "requests": sum(answers.values()),
        "answers": dict(answers),
        "5xx": sum(c for s, c in answers.items() if s >= 500),
        "lost": 50 - len(set(stored)),
        "duplicates": len(stored) - len(set(stored)),
    }


def _same_image(base: str, headers: dict[str, str]) -> dict[str, Any]:
    """Eight writers send experiences carrying one new image at the same moment."""
    from bench.fault_cases import _frame, _png

    answers: Counter[int] = Counter()
    frame = _frame(_png((12, 9)))
    gate = threading.Barrier(8)

    def work(n: int) -> None:
        with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
            gate.wait(30)
            body = step(client_id=f"img-{n}", **frame)
            answers[client.post("/v1/spaces/other/experiences", json=body).status_code] += 1

    _threads(8, work)
    with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
        items = client.get("/v1/spaces/other/experiences", params={"limit": 500}).json()["items"]
        uris = {
            f["uri"]
            for e in items
            if e["client_id"].startswith("img-")
            for f in e["observation"]["keyframes"]
        }
        readable = sum(1 for uri in uris if client.get(uri).status_code == 200)
    return {
        "requests": 8,
        "answers": dict(answers),
        "5xx": sum(c for s, c in answers.items() if s >= 500),
        "files": len(uris),
        "readable": readable,
    }


def _one_etag(base: str, headers: dict[str, str], rounds: int = 10) -> dict[str, Any]:
    """Two PATCHes of a space with the same ETag, at once, round after round."""
    outcomes: Counter[str] = Counter()
    answers: Counter[int] = Counter()
    with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
        for _ in range(rounds):
            etag = client.get("/v1/spaces/other").headers["etag"]
            got: list[int] = []
            gate = threading.Barrier(2)

            def work(n: int, etag: str = etag, got: list[int] = got, gate: Any = gate) -> None:
                with httpx.Client(base_url=base, headers=headers, timeout=60) as mine:
                    gate.wait(30)
                    got.append(
                        mine.patch(
                            "/v1/spaces/other",
                            json={"config": {"n_max": 100 + n}},
                            headers={"If-Match": etag},
                        ).status_code
                    )

            _threads(2, work)
            answers.update(got)
            outcomes["one won, one 412" if sorted(got) == [200, 412] else f"{sorted(got)}"] += 1
    return {
        "requests": 2 * rounds,
        "answers": dict(answers),
        "rounds": dict(outcomes),
        "5xx": sum(c for s, c in answers.items() if s >= 500),
    }


def _writers_under(
    base: str, headers: dict[str, str], fault: Any, seconds: float
) -> dict[str, Any]:
    """Four writers post for ``seconds`` while ``fault(stop)`` runs; what came of it."""
    answers: Counter[int] = Counter()
    acked: set[str] = set()
    lock = threading.Lock()
    stop = threading.Event()

    def work(n: int) -> None:
        with httpx.Client(base_url=base, headers=headers, timeout=30) as client:
            count = 0
            while not stop.is_set():
                cid = f"out-{n}-{count}"
                count += 1
                try:
                    status = client.post(
                        "/v1/spaces/other/experiences", json=step(client_id=cid)
                    ).status_code
                except httpx.HTTPError:
                    status = 0
                with lock:
                    answers[status] += 1
                    if status in (200, 201):
                        acked.add(cid)

    breaker = threading.Thread(target=fault, args=(stop,))
    writers = [threading.Thread(target=work, args=(n,)) for n in range(4)]
    for thread in (*writers, breaker):
        thread.start()
    time.sleep(seconds)
    stop.set()
    for thread in (*writers, breaker):
        thread.join(60)
    time.sleep(0.5)
    with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
        stored = set(_all_client_ids(client, "other"))
        after = client.get("/v1/spaces/other/stats").status_code
    return {
        "requests": sum(answers.values()),
        "answers": {str(k): v for k, v in sorted(answers.items())},
        "500": sum(c for s, c in answers.items() if s >= 500 and s != 503),
        "503": answers.get(503, 0),
        "acknowledged": len(acked),
        "lost": len(acked - stored),
        "reads_after": after,
    }


def _postgres_outage(url: str) -> Any:
    engine = create_engine(url, isolation_level="AUTOCOMMIT")
    database = make_url(url).database

    def fault(stop: threading.Event) -> None:
        with engine.connect() as connection:
            while not stop.is_set():
                connection.execute(
                    text(
                        "SELECT pg_terminate_backend(pid) FROM pg_stat_activity "
                        "WHERE datname = :db AND pid <> pg_backend_pid()"
                    ),
                    {"db": database},
                )
                time.sleep(0.15)
        engine.dispose()

    return fault


def _sqlite_lock_holder(path: Path) -> Any:
    def fault(stop: threading.Event) -> None:
        holder = sqlite3.connect(path, isolation_level=None, timeout=30)
        while not stop.is_set():
            holder.execute("BEGIN IMMEDIATE")
            time.sleep(0.8)  # past the server's 200 ms busy timeout
            holder.execute("COMMIT")
            time.sleep(0.4)
        holder.close()

    return fault


def _guarded(run_fault: Any) -> dict[str, Any]:
    """A fault's figures, or what stopped it from finishing (older code may not survive it)."""
    try:
        figures: dict[str, Any] = run_fault()
    except Exception as error:  # recorded in the results, not hidden
        return {"did_not_finish": f"{type(error).__name__}: {error}"}
    return figures


def _database(backend: str, folder: Path) -> AbstractContextManager[str]:
    if backend == "postgres":
        return fresh_postgres()
    return nullcontext(f"sqlite:///{folder / 'matrix.db'}")


def run(backend: str, fuzz: int, seed: int) -> dict[str, Any]:
    cases = fixed_cases() + fuzz_cases(fuzz, seed)
    with (
        tempfile.TemporaryDirectory(prefix="pm-matrix-") as tmp,
        _database(backend, Path(tmp)) as url,
    ):
        env = {**ENV}
        if backend == "sqlite":
            env["PHYSMEM_SQLITE_BUSY_TIMEOUT_MS"] = "200"
        with service(database_url=url, env=env) as (base, admin, _):
            headers = {"Authorization": f"Bearer {admin}"}
            with httpx.Client(base_url=base, headers=headers, timeout=60) as client:
                known = _prepare(client)
                # Each case says which key it sends, if any: no default header here.
                with httpx.Client(base_url=base, timeout=60) as bare:
                    answered = [(case, _send(bare, case, known, admin)) for case in cases]
                reads = _reads_afterwards(client)
            if backend == "postgres":
                outage = "connections terminated every 150 ms for 4 s"
                fault = _postgres_outage(url)
            else:
                outage = "write lock held 0.8 s of every 1.2 s by another process for 4 s"
                fault = _sqlite_lock_holder(Path(make_url(url).database or ""))
            faults = {
                name: _guarded(run_fault)
                for name, run_fault in (
                    (
                        "one client_id from 8 clients at once",
                        partial(_duplicate_retries, base, headers),
                    ),
                    ("one new image from 8 writers at once", partial(_same_image, base, headers)),
                    ("two PATCHes with one ETag", partial(_one_etag, base, headers)),
                    (outage, partial(_writers_under, base, headers, fault, 4.0)),
                )
            }
    groups: dict[str, dict[str, int]] = {}
    for case, status in answered:
        group = groups.setdefault(case.group, {"cases": 0, "unexpected": 0, "5xx": 0})
        group["cases"] += 1
        group["unexpected"] += status not in case.expect
        group["5xx"] += status >= 500 or status == 0
    return {
        "cases": len(answered),
        "5xx": sum(g["5xx"] for g in groups.values()),
        "unexpected": [
            {"case": f"{c.group}: {c.name}", "status": s, "allowed": sorted(c.expect)[:6]}
            for c, s in answered
            if s not in c.expect
        ],
        "groups": groups,
        "reads_afterwards": reads,
        "faults": faults,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", choices=["postgres", "sqlite", "both"], default="both")
    parser.add_argument("--fuzz", type=int, default=600)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="bench/results/reliability-matrix.json")
    parser.add_argument(
        "--label", default="this branch", help="which code the servers ran, for the record"
    )
    args = parser.parse_args()
    backends = ["sqlite", "postgres"] if args.backend == "both" else [args.backend]
    results: dict[str, Any] = {"label": args.label, "fuzz": args.fuzz, "seed": args.seed}
    for backend in backends:
        results[backend] = run(backend, args.fuzz, args.seed)
        outcome = results[backend]
        print(
            f"{backend}: {outcome['cases']} cases, {outcome['5xx']} 5xx, "
            f"{len(outcome['unexpected'])} unexpected; reads {outcome['reads_afterwards']}"
        )
        for name, fault in outcome["faults"].items():
            print(f"  {name}: {fault}")
    save_results(args.out, results)


if __name__ == "__main__":
    main()
