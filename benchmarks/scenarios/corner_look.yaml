# The corner map (scenarios/maps/corner.yaml) with the hallway without looking switched off (detour_now:
# false, the paper's forced look): every mission looks at least once, so the planners' and
# the criteria's work shows in 2-D. Used by the 2-D sweeps of benchmarks/RESULTS.md.
world2d:
  detour_now: false
  boundary: [[0.0, 0.0], [16.0, 0.0], [16.0, 20.0], [0.0, 20.0]]
  obstacles:
    - [[2.0, 2.0], [8.0, 2.0], [8.0, 18.0], [2.0, 18.0]]       # the block the corridors go round
    - [[10.0, 0.0], [16.0, 0.0], [16.0, 15.5], [10.0, 15.5]]   # solid east of the side corridor
    - [[8.0, 15.0], [8.55, 15.0], [8.55, 15.5], [8.0, 15.5]]   # cabinet, west jamb
    - [[9.45, 15.0], [10.0, 15.0], [10.0, 15.5], [9.45, 15.5]] # cabinet, east jamb
  start: [5.0, 1.0]
  goal: [13.0, 18.0]
  gates:
    - name: cabinets
      jambs: [[8.55, 15.25], [9.45, 15.25]]
      p_passable: 0.4
      sigma0: 0.2
  robot_width: 0.7
  v_max: 0.5
  t_obs: 2.0
  k: 2.0
  vision: {a: 0.01, n: 2.0, d_exact: 0.5, range: 12.0, max_angle_deg: 80.0}
