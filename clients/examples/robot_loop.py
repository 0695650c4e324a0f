"""Robot controller: record what each action did, through a durable outbox.

PHYSMEM_URL=... PHYSMEM_KEY=<robot key> python robot_loop.py
"""

import os
import random
import tempfile
from pathlib import Path

from physmem_client import Episode, MemoryClient, Outbox, RetryPolicy

url, key = os.environ.get("PHYSMEM_URL", "http://127.0.0.1:8000"), os.environ["PHYSMEM_KEY"]
rng = random.Random(7)
outbox_file = Path(os.environ.get("PHYSMEM_OUTBOX", Path(tempfile.gettempdir()) / "arm-1.db"))

client = MemoryClient(url, key, space="bricks", retry=RetryPolicy(attempts=1))
# Experiences go to disk first; if the service is unreachable the robot keeps working and
# the outbox sends everything, exactly once, when it is back.
with Outbox(outbox_file, client, robot="arm-1") as outbox:
    for number in range(3):
        with Episode(outbox, f"arm-1-{number}", robot="arm-1") as episode:
            for _ in range(5):
                blocked = rng.sample(["red", "green"], rng.choice([0, 1]))
                state = {"action_type": "insert", "target_blocked_by_colors": blocked}
                episode.record(
                    "insert",
                    success=not blocked,
                    symbolic_state=state,
                    fail_tag="no_progress" if blocked else None,
                )
            episode.finish(success=True)
    outbox.flush(timeout=30)
    print(f"sent; {outbox.pending()} pending, {len(outbox.rejected())} refused")
client.close()
