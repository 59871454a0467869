# The paper's fourth case: initial p_passable 0.8 (the gate is probably wide enough).
# Shows: the FSS lies right next to x* from the first cycle and the robot commits within a
# cycle or two, observing close to the gate and passing. (In the paper the FSS is empty at
# once and the initial incumbent is executed immediately; pacexec's planner may keep one or two
# candidates next to x* for a cycle.)
description: initial p_passable 0.8, the FSS is at x* at once
world:
  # The paper's plans always look before they decide, and its Fig. 11 and Fig. 12 rely
  # on that: keep the forced look to reproduce them (docs/model.md section 10; with the
  # default, true, the robot may take the hallway at once where not looking pays).
  detour_now: false
  p_passable: 0.8
seed: 0
planner:
  tau: 0.05
