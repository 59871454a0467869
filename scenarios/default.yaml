# The default mission: the model page's world (Miura & Shirai 1998, Fig. 7) with every
# parameter written out, and the paper's middle case, an initial p_passable of 0.4, with one
# change: the robot starts 5 m before x*, not 10 m. In the model page's world a robot that
# never looks takes the hallway in 60 s, which beats every plan that looks first up to
# p_passable 0.55, so the planning this library is about would matter only from 0.6 on (model
# page section 10). From 5 m the hallway still takes 60 s while a look costs half the drive,
# and looking pays from p 0.2 upwards (benchmarks/RESULTS.md, "Where looking pays"). It may still
# take the hallway without looking (detour_now, default true) where that is cheaper.
# Shows: planning hidden behind acting (the hiding strategy, model page section 7): the first
# cycle comes in one-candidate slices, so the robot drives towards the nearest subgoal candidate
# almost at once while the planner narrows the FSS, commits when more thinking would cost more
# than it saves, and prepares the next episode while it drives and observes. The paper's
# parallel method is `--strategy parallel`; try `python -m pacexec scenarios/default.yaml
# --strategy all`.
description: the model page's defaults, initial p_passable 0.4
world:
  x0: 5.0           # start of the robot [m]: 5 m before x* (see above)
  x_star: 10.0      # zero-uncertainty point, just before the gate [m]
  x_gate: 10.5      # the gate [m]
  l_after: 5.0      # gate to destination [m]
  l_detour: 30.0    # from x0 back through the hallway to the destination [m]
  v_max: 0.5        # top speed [m/s]
  t_obs: 2.0        # one observation [s]
  robot_width: 0.7  # W [m]
  sigma0: 0.2       # prior standard deviation of the gate width [m]
  p_passable: 0.4   # initial P(w > W); sets the prior mean mu0
  vision_a: 0.01    # vision noise s(x) = a (x* - x)^n [m]
  vision_n: 2.0
  k: 2.0            # confidence multiplier of the classification
  detour_now: true  # the robot may take the hallway without looking
true_width: null    # null: sampled from the prior with the seed
seed: 0
strategy: hiding
clock: virtual
planner:
  n_grid: 21        # candidate observation points on [x0, x*]
  n_bins: 8         # bins K of an expanded unknown state
  tau: 0.05         # modelled compute time of one (bin x action) evaluation [s]; chosen
                    # so that planning is a visible share of the sequential mission
  timing: modelled  # deterministic: tau per evaluation
