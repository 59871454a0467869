# The default mission with a flaky robot: the camera fails its first two observations and the
# second motion command answers half a second late (faults injected into the simulated robot;
# see `pacexec schema`, FaultPlan). The executive observes again where the robot stands (up to
# executive.observe_retries more times), so the mission still ends normally, a little later.
# Shows: faults: injects seeded faults; `--trace FILE` records each observation-failed event.
# Try `python -m pacexec scenarios/faults.yaml --strategy all`, then set times: 3 (every try
# before x* fails: the robot falls back to the feasible plan and observes at x*) or
# observe_fallback: stop (the mission ends in a fault, exit status 1).
description: the default mission with a camera that fails twice and a late motion command
world:
  x0: 5.0          # as in default.yaml: 5 m before x*, where looking pays at p 0.4
  p_passable: 0.4
true_width: 0.9
seed: 0
planner:
  tau: 0.05
executive:
  call_timeout: 5.0      # deadline of each robot call [s]
  observe_retries: 2     # observations tried again after a failure
  observe_fallback: feasible
faults:
  seed: 1
  rules:
    - {call: observe, nth: 1, times: 2}                # the 1st and 2nd observe() raise
    - {call: move_to, nth: 2, effect: delay, delay: 0.5}
