"""The tables of RELIABILITY.md, printed from the committed results files.

python -m bench.reliability_report
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

RESULTS = Path("bench/results")
BACKENDS = ("sqlite", "postgres")


def _load(name: str) -> dict[str, Any] | None:
    path = RESULTS / name
    return json.loads(path.read_text()) if path.exists() else None


def _row(*cells: object) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def matrix(after: dict[str, Any], before: dict[str, Any] | None) -> list[str]:
    lines = [
        _row(
            "group",
            "cases",
            *(f"5xx {b}" for b in BACKENDS),
            *(f"5xx {b}, {before['label']}" for b in BACKENDS) if before else (),
        ),
        _row(*["---"] * (2 + 2 * len(BACKENDS) if before else 2 + len(BACKENDS))),
    ]
    groups = after[BACKENDS[0]]["groups"]
    for group, figures in groups.items():
        cells: list[object] = [group, figures["cases"]]
        cells += [after[b]["groups"][group]["5xx"] for b in BACKENDS]
        if before:
            cells += [before[b]["groups"].get(group, {}).get("5xx", "-") for b in BACKENDS]
        lines.append(_row(*cells))
    total: list[object] = ["all", after[BACKENDS[0]]["cases"]]
    total += [after[b]["5xx"] for b in BACKENDS]
    if before:
        total += [before[b]["5xx"] for b in BACKENDS]
    lines.append(_row(*total))
    return lines


def reads(after: dict[str, Any], before: dict[str, Any] | None) -> list[str]:
    lines = [
        _row(
            "read after the cases",
            *BACKENDS,
            *(f"{b}, {before['label']}" for b in BACKENDS) if before else (),
        ),
        _row(*["---"] * (1 + 2 * len(BACKENDS) if before else 1 + len(BACKENDS))),
    ]
    for name in after[BACKENDS[0]]["reads_afterwards"]:
        cells: list[object] = [name, *(after[b]["reads_afterwards"][name] for b in BACKENDS)]
        if before:
            cells += [before[b]["reads_afterwards"].get(name, "-") for b in BACKENDS]
        lines.append(_row(*cells))
    return lines


def faults(results: dict[str, Any]) -> list[str]:
    lines = [
        _row("backend", "fault", "requests", "answers", "5xx (not 503)", "503", "lost"),
        _row(*["---"] * 7),
    ]
    for backend in BACKENDS:
        for name, figures in results[backend]["faults"].items():
            if "did_not_finish" in figures:
                lines.append(_row(backend, name, "-", figures["did_not_finish"], "-", "-", "-"))
                continue
            answers = ", ".join(f"{k}: {v}" for k, v in sorted(figures["answers"].items()))
            if "rounds" in figures:
                answers += "; rounds: " + ", ".join(
                    f"{k} x{v}" for k, v in figures["rounds"].items()
                )
            if "files" in figures:
                answers += f"; {figures['files']} file, {figures['readable']} readable"
            errors = figures.get("500", figures.get("5xx", 0))
            lost = figures.get("lost", "-")
            if "duplicates" in figures:
                lost = f"{lost} (duplicates {figures['duplicates']})"
            lines.append(
                _row(
                    backend, name, figures["requests"], answers, errors, figures.get("503", 0), lost
                )
            )
    return lines


def replicas(runs: list[dict[str, Any]]) -> list[str]:
    lines = [_row("code", "backend", "rounds", "both replicas up", "why not"), _row(*["---"] * 5)]
    for run in runs:
        for backend in ("postgres", "sqlite"):
            figures = run[backend]
            why = sorted({p for r in figures["rounds"] for p in r["problems"]})
            lines.append(
                _row(
                    run["label"],
                    backend,
                    run["rounds"],
                    f"{figures['both_up']} of {run['rounds']}",
                    "; ".join(why) or "-",
                )
            )
    return lines


def kill9(run: dict[str, Any]) -> list[str]:
    lines = [
        _row(
            "backend",
            "rounds",
            "acknowledged",
            "lost",
            "duplicates",
            "keyframes unreadable",
            "resend stores each once",
        ),
        _row(*["---"] * 7),
    ]
    for backend in ("postgres", "sqlite"):
        figures = run[backend]
        lines.append(
            _row(
                backend,
                run["rounds"],
                figures["acknowledged"],
                figures["lost"],
                figures["duplicates"],
                figures["keyframes_unreadable"],
                "yes" if figures["resend_stored_each_once"] else "no",
            )
        )
    return lines


def main() -> None:
    after, before = _load("reliability-matrix.json"), _load("reliability-matrix-before.json")
    sections: list[tuple[str, list[str]]] = []
    if after:
        sections += [
            ("Bad input: 5xx answers per group", matrix(after, before)),
            ("Reads of everything stored, after the cases", reads(after, before)),
            ("Faults", faults(after)),
        ]
        if before:
            sections.append((f"Faults, {before['label']}", faults(before)))
    runs = [
        r
        for r in (_load("reliability-replicas.json"), _load("reliability-replicas-before.json"))
        if r
    ]
    if runs:
        sections.append(("Two replicas started at once on a new database", replicas(runs)))
    if (killed := _load("reliability-kill9.json")) is not None:
        sections.append(("kill -9 under eight writers", kill9(killed)))
    for title, lines in sections:
        print(f"### {title}\n")
        print("\n".join(lines))
        print()


if __name__ == "__main__":
    main()
