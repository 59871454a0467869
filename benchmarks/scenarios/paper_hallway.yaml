# The model page's world (the paper's corridor, x0 = 0) with the hallway allowed: the robot may
# take it without looking (docs/model.md section 10). scenarios/p040.yaml is the same world
# with the paper's forced look. benchmarks/RESULTS.md, "The hallway without looking".
description: the model page's world, the hallway without looking allowed
world:
  p_passable: 0.4
  detour_now: true
seed: 0
planner:
  tau: 0.05
