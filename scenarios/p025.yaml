# The paper's Fig. 11, second case: initial p_passable 0.25.
# Shows: the FSS lies further towards x* than for 0.1, and the first action is faster.
description: Fig. 11, initial p_passable 0.25
world:
  # The paper's plans always look before they decide, and its Fig. 11 and Fig. 12 rely
  # on that: keep the forced look to reproduce them (docs/model.md section 10; with the
  # default, true, the robot may take the hallway at once where not looking pays).
  detour_now: false
  p_passable: 0.25
seed: 0
planner:
  tau: 0.05
