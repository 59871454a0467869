# The office map (scenarios/maps/office.yaml) with the hallway without looking switched off (detour_now:
# false, the paper's forced look): every mission looks at least once, so the planners' and
# the criteria's work shows in 2-D. Used by the 2-D sweeps of benchmarks/RESULTS.md.
world2d:
  detour_now: false
  boundary: [[0.0, 0.0], [16.0, 0.0], [16.0, 11.0], [0.0, 11.0]]
  obstacles:
    - [[1.5, 8.0], [14.5, 8.0], [14.5, 8.2], [1.5, 8.2]]     # the wall between room and hallway
    - [[7.7, 0.0], [8.3, 0.0], [8.3, 1.8], [7.7, 1.8]]       # cabinet, against the lower wall
    - [[7.6, 1.8], [8.4, 1.8], [8.4, 4.0], [7.6, 4.0]]       # desk below the gap
    - [[7.6, 5.0], [8.4, 5.0], [8.4, 7.2], [7.6, 7.2]]       # desk above the gap
    - [[7.7, 7.2], [8.3, 7.2], [8.3, 8.0], [7.7, 8.0]]       # cabinet, up to the hallway wall
    - [[3.0, 5.6], [4.6, 5.6], [4.6, 6.4], [3.0, 6.4]]       # a desk on the start's side
    - [[4.2, 0.0], [4.8, 0.0], [4.8, 1.5], [4.2, 1.5]]       # a cabinet on the start's side
    - [[5.9, 3.0], [6.2, 2.7], [6.5, 3.0], [6.2, 3.3]]       # a waste-paper bin
    - [[10.5, 1.0], [12.0, 1.0], [12.0, 1.8], [10.5, 1.8]]   # desks on the goal's side
    - [[11.0, 5.5], [12.5, 5.5], [12.5, 6.3], [11.0, 6.3]]
    - [[15.4, 2.0], [16.0, 2.0], [16.0, 5.0], [15.4, 5.0]]   # a cabinet on the far wall
  start: [1.5, 4.5]
  goal: [14.5, 4.5]
  gates:
    - name: gap
      jambs: [[8.0, 4.0], [8.0, 5.0]]
      p_passable: 0.4
      sigma0: 0.2
  robot_width: 0.7
  v_max: 0.5
  t_obs: 2.0
  k: 2.0
  vision: {a: 0.01, n: 2.0, d_exact: 0.5, range: 12.0, max_angle_deg: 80.0}
