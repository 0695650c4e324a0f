"""Operator: create a space, hand out keys, seed a prior principle, read what memory holds.

PHYSMEM_URL=http://127.0.0.1:8000 PHYSMEM_KEY=<admin key> python operator_setup.py
"""

import json
import os

from physmem_client import MemoryClient, RuleChanges, RuleDraft, TaskCard

url, key = os.environ.get("PHYSMEM_URL", "http://127.0.0.1:8000"), os.environ["PHYSMEM_KEY"]

with MemoryClient(url, key, space="bricks") as admin:
    admin.create_space(
        "bricks",
        TaskCard(
            name="brick insertion",
            description="insert every brick into the board",
            actions=["pick up", "put down", "reorient", "insert", "done"],
            key_properties=["target_blocked_by_colors", "dependencies_satisfied"],
        ),
    )
    robot = admin.create_key("robot", ["bricks"], name="arm-1")
    planner = admin.create_key("planner", ["bricks"], name="planner-1")
    prior = admin.add_rule(
        RuleDraft(
            type="AVOID",
            statement="Do not insert a brick while another brick blocks its slot.",
            actions=["insert"],
            when={"key": "target_blocked_by_colors", "op": "nonempty"},
            confidence=0.9,
        )
    )
    prior = admin.update_rule(prior, RuleChanges(pinned=True))  # never decays or demotes
    print(
        json.dumps(
            {
                "robot_key": robot.key,
                "planner_key": planner.key,
                "principle": prior.id,
                "pinned": prior.pinned,
            }
        )
    )
