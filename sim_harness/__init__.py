"""The PhysMem benchmark harness: the brick-insertion task, planners and memory conditions."""

from gymnasium.envs.registration import register, registry

if "PhysMemBricks-v0" not in registry:
    register(id="PhysMemBricks-v0", entry_point="sim_harness.bricks.env:BrickInsertionEnv")
