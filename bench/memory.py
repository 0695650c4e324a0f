"""Service RSS idle and after 100,000 experiences (hashing embedder; minilm is not built yet).

python -m bench.memory [--experiences 100000]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import httpx

from bench._server import rss_mb, service
from bench.ingest import _items


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiences", type=int, default=100_000)
    parser.add_argument("--out", default="bench/results/memory.json")
    args = parser.parse_args()
    with (
        service(env={"PHYSMEM_SCHEDULER": "false"}) as (url, key, pid),
        httpx.Client(
            base_url=url, headers={"Authorization": f"Bearer {key}"}, timeout=120
        ) as client,
    ):
        assert pid is not None
        idle = rss_mb(pid)
        client.post(
            "/v1/spaces", json={"name": "m", "task": {"name": "m"}, "config": {"n_max": 10**7}}
        ).raise_for_status()
        items = _items("m", args.experiences)
        for start in range(0, len(items), 1000):
            client.post(
                "/v1/spaces/m/experiences", json={"experiences": items[start : start + 1000]}
            ).raise_for_status()
        loaded = rss_mb(pid)
        client.post("/v1/spaces/m/consolidate").raise_for_status()
        after_cycle = rss_mb(pid)
    result = {
        "idle_mb": round(idle, 1),
        "after_experiences_mb": round(loaded, 1),
        "after_a_cycle_mb": round(after_cycle, 1),
        "experiences": args.experiences,
    }
    print(json.dumps(result))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
