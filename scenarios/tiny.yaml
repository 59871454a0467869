# A tiny mission for the wall clock: the default world made twenty times faster (distances
# / 10, speed x 2, observing 0.1 s, vision noise rescaled so that s(x) is the same at the same
# fraction of the way to x*), with a small tau so that the planner still refines over a few
# cycles (cases 2-a and 1, then commit at once). A run takes about 2 s of real time.
# Shows: `--clock wall` makes the same decisions in the same order as the virtual clock.
description: the default world, twenty times faster, for wall-clock runs
world:
  # The paper's forced look (docs/model.md section 10): a robot in this world that may take
  # the hallway does so at once, and a run that plans over a few cycles is the point here.
  detour_now: false
  x_star: 1.0
  x_gate: 1.05
  l_after: 0.5
  l_detour: 3.0
  v_max: 1.0
  t_obs: 0.1
  vision_a: 1.0
  p_passable: 0.4
true_width: 0.9
seed: 0
planner:
  tau: 0.0003
