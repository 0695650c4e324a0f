"""Prompt block size against k and against the number of rules a space holds.

    python -m bench.tokens [--rules 10,100,1000] [--k 1,3,5,10,20]

In-process on a temporary SQLite database. Every rule applies to the query, so k decides the
size; the number of rules held should not.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from bench._server import migrated_settings, save_results
from service.app import create_app

KEY = "pm_bench_" + "k" * 20
STATEMENT = "Avoid inserting brick {n} while another brick still blocks its slot in the board."


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rules", default="10,100,1000")
    parser.add_argument("--k", default="1,3,5,10,20")
    parser.add_argument("--out", default="bench/results/tokens.json")
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    headers = {"Authorization": f"Bearer {KEY}"}
    for count in (int(v) for v in args.rules.split(",")):
        with migrated_settings(KEY) as settings, TestClient(create_app(settings)) as client:
            client.post("/v1/spaces", headers=headers, json={"name": "t", "task": {"name": "t"}})
            rules = [
                {
                    "type": "AVOID",
                    "statement": STATEMENT.format(n=n),
                    "actions": ["insert"],
                    "when": {"key": "brick", "op": "ne", "value": f"b{n}"},
                    "confidence": 0.6 + 0.4 * (n % 10) / 10,
                }
                for n in range(count)
            ]
            client.post(
                "/v1/spaces/t/import",
                headers=headers,
                json={
                    "principles": rules,
                    "hypotheses": [
                        {
                            **rule,
                            "when": {"key": "brick", "op": "ne", "value": f"h{n}"},
                            "statement": "Reorient a lying brick before inserting it, then retry.",
                        }
                        for n, rule in enumerate(rules[:3])
                    ],
                },
            )
            for k in (int(v) for v in args.k.split(",")):
                served = client.get(
                    "/v1/spaces/t/context",
                    headers=headers,
                    params={"k": k, "action_type": "insert", "state": json.dumps({"brick": "x"})},
                ).json()
                rows.append(
                    {
                        "rules": count,
                        "k": k,
                        "principles": len(served["principles"]),
                        "hypotheses": len(served["hypotheses"]),
                        "characters": len(served["prompt_block"]),
                        "token_estimate": served["token_estimate"],
                    }
                )
                print(json.dumps(rows[-1]))
    save_results(Path(args.out), rows)


if __name__ == "__main__":
    main()
