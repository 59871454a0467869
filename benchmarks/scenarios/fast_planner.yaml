# The default world (scenarios/default.yaml) with a planner ten times faster: tau = 0.005 s per
# (bin x action) evaluation, so cycle 0 costs 8 x 21 x 0.005 = 0.84 s instead of 8.4 s.
# Used by benchmarks/RESULTS.md for the sensitivity of Fig. 12 to the planner's speed:
#   python -m pacexec sweep benchmarks/scenarios/fast_planner.yaml --samples 500
description: the default world with tau 0.005 (a planner ten times faster)
seed: 0
planner:
  tau: 0.005
