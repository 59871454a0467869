# The paper's Fig. 11, third case: initial p_passable 0.4.
# Shows: the FSS lies nearer x* still and the first action is faster again; here the
# sequential method's planning takes a visible share of its mission time, which the parallel
# method hides behind motion.
description: Fig. 11, initial p_passable 0.4
world:
  # The paper's plans always look before they decide, and its Fig. 11 and Fig. 12 rely
  # on that: keep the forced look to reproduce them (docs/model.md section 10; with the
  # default, true, the robot may take the hallway at once where not looking pays).
  detour_now: false
  p_passable: 0.4
seed: 0
planner:
  tau: 0.05
