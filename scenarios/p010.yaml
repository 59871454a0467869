# The paper's Fig. 11, first case: initial p_passable 0.1 (the gate is probably too narrow).
# Shows: the FSS lies near the start, where an early, cheap look can confirm the likely detour;
# the robot's first action comes after a few cycles of planning.
description: Fig. 11, initial p_passable 0.1
world:
  # The paper's plans always look before they decide, and its Fig. 11 and Fig. 12 rely
  # on that: keep the forced look to reproduce them (docs/model.md section 10; with the
  # default, true, the robot may take the hallway at once where not looking pays).
  detour_now: false
  p_passable: 0.1
seed: 0
planner:
  tau: 0.05
