# The paper's fourth case: initial p_passable 0.8 (the gate is probably wide enough).
# Shows: the FSS lies right next to x* from the first cycle and the robot commits within a
# cycle or two, observing close to the gate and passing. (In the paper the FSS is empty at
# once and the initial incumbent is executed immediately; pacexec's planner may keep one or two
# candidates next to x* for a cycle.)
description: initial p_passable 0.8, the FSS is at x* at once
world:
  p_passable: 0.8
seed: 0
planner:
  tau: 0.05
