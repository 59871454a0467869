# The paper's Fig. 11, second case: initial p_passable 0.25.
# Shows: the FSS lies further towards x* than for 0.1, and the first action is faster.
description: Fig. 11, initial p_passable 0.25
world:
  p_passable: 0.25
seed: 0
planner:
  tau: 0.05
