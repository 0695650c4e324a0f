"""Where a server's time went, from a `py-spy record --format raw` file (collapsed stacks).

    python -m bench.pyspy_shares PROFILE [--out bench/results/NAME.json]

Each sample is put under the request or job its stack belongs to (a record, an episode end, a
context read, the scheduler's consolidation cycle) and called waiting when its innermost frame
is a database call or an idle thread or event loop, else Python. Writes the shares, and the
functions of the service with the largest share of each group's Python and waiting samples.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path
from typing import Any

from bench._server import save_results

GROUPS = (
    ("cycle", "Consolidator"),
    ("record", "record_experiences"),
    ("end", "end_episode"),
    ("context", "get_context"),
)
WAITING = ("do_execute", "do_commit", "do_rollback", "Condition.wait", "Runner.run")


def shares(lines: list[str], top: int = 12) -> dict[str, Any]:
    total = 0
    kinds: Counter[tuple[str, str]] = Counter()
    inside: dict[str, Counter[str]] = {}
    waits: dict[str, Counter[str]] = {}
    for line in lines:
        if not line.strip():
            continue
        stack, count = line.rsplit(" ", 1)
        n = int(count)
        total += n
        frames = stack.split(";")
        group = next((g for g, mark in GROUPS if any(mark in f for f in frames)), "other")
        waiting = any(mark in frames[-1] for mark in WAITING)
        kinds[(group, "waiting" if waiting else "python")] += n
        seen = (waits if waiting else inside).setdefault(group, Counter())
        for frame in set(frames):
            if "service/" in frame:
                seen[frame] += n
    return {
        "samples": total,
        "shares_percent": {
            f"{group} {kind}": round(n / total * 100, 1) for (group, kind), n in kinds.most_common()
        },
        "python_samples_by_function_percent_of_group": {
            group: {
                frame: round(n / kinds[(group, "python")] * 100, 1)
                for frame, n in seen.most_common(top)
            }
            for group, seen in inside.items()
        },
        "waiting_samples_by_function_percent_of_group": {
            group: {
                frame: round(n / kinds[(group, "waiting")] * 100, 1)
                for frame, n in seen.most_common(top)
            }
            for group, seen in waits.items()
            if group != "other"
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("profile")
    parser.add_argument("--out")
    args = parser.parse_args()
    found = shares(Path(args.profile).read_text().splitlines())
    if args.out:
        save_results(args.out, found)
    print(json.dumps(found["shares_percent"], indent=2))


if __name__ == "__main__":
    main()
