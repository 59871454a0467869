# The paper's Fig. 11, first case: initial p_passable 0.1 (the gate is probably too narrow).
# Shows: the FSS lies near the start, where an early, cheap look can confirm the likely detour;
# the robot's first action comes after a few cycles of planning.
description: Fig. 11, initial p_passable 0.1
world:
  p_passable: 0.1
seed: 0
planner:
  tau: 0.05
