# The gate behind a corner. The robot starts in a corridor along the bottom of a block, 3 m
# short of its corner; a side corridor turns north at the block's south-east corner and ends
# at two cabinets whose gap (0.9 m) is the gate into the room where the goal is. The hallway
# goes the other way round the block: back west, north along its west side and east along its
# top into the room (about 31 m against 22 m through the gap).
# Shows: every candidate lies beyond the corner (a point of the bottom corridor is either out of
# range of the gate or cannot see up the side corridor), so every candidate's shortest path
# from the start runs round that one corner, and under the strict consistency criterion the
# robot may drive towards the corner while it plans.
world2d:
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
