"""Planner: before each decision, ask memory what applies and build the prompt.

PHYSMEM_URL=... PHYSMEM_KEY=<planner key> python planner_loop.py
"""

import os

from physmem_client import MemoryClient, compose, evaluate

url, key = os.environ.get("PHYSMEM_URL", "http://127.0.0.1:8000"), os.environ["PHYSMEM_KEY"]
state = {"action_type": "insert", "target_blocked_by_colors": ["red"], "holding": "blue"}

with MemoryClient(url, key, space="bricks") as memory:
    context = memory.context(action_type="insert", state=state)
    prompt = compose(
        task="Insert every brick into the board.",
        actions={
            "pick up X": "grasp brick X",
            "insert": "put the held brick into its slot",
            "put down": "release the held brick",
            "reorient": "turn the held brick",
        },
        guidance=["A brick that blocks another must come out first."],
        state=state,
        context=context,
        last_actions=["insert blue", "insert blue", "insert blue"],
    )
    print(prompt.text)
    print(f"\n(about {prompt.token_estimate} tokens)")
    # A planner can also check a candidate action against the rules locally, no round trip.
    for rule in context.principles:
        verdict = "predicts failure" if rule.expect == "failure" else "predicts success"
        if evaluate(rule.when, state):
            print(f"{rule.id}: {verdict} for insert here")
