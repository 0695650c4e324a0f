"""Service RSS idle, after 100,000 experiences, and after a consolidation cycle.

python -m bench.memory [--experiences 100000] [--embedder minilm]

With `minilm` the cycle loads the model (once per process) and embeds the distinct states.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import httpx

from bench._server import rss_mb, save_results, service
from bench.ingest import _items


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiences", type=int, default=100_000)
    parser.add_argument("--embedder", default="hashing", choices=["hashing", "minilm"])
    parser.add_argument("--out", default=None)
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
            "/v1/spaces",
            json={
                "name": "m",
                "task": {"name": "m"},
                "config": {"n_max": 10**7, "embedder": args.embedder},
            },
        ).raise_for_status()
        items = _items("m", args.experiences, None)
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
        "embedder": args.embedder,
    }
    print(json.dumps(result))
    suffix = "" if args.embedder == "hashing" else f"-{args.embedder}"
    out = Path(args.out or f"bench/results/memory{suffix}.json")
    save_results(out, result)


if __name__ == "__main__":
    main()
