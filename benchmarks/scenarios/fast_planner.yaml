# The model page's world (scenarios/p040.yaml, the forced look) with a planner ten times
# faster: tau = 0.005 s per (bin x action) evaluation, so cycle 0 costs 8 x 21 x 0.005 = 0.84 s
# instead of 8.4 s.
# Used by benchmarks/RESULTS.md for the sensitivity of Fig. 12 to the planner's speed:
#   python -m pacexec sweep benchmarks/scenarios/fast_planner.yaml --samples 500
description: the model page's world with tau 0.005 (a planner ten times faster)
world:
  # the paper's forced look, as when the figures of RESULTS.md were recorded with this file
  # (scenarios/p040.yaml's world; docs/model.md section 10)
  detour_now: false
seed: 0
planner:
  tau: 0.005
