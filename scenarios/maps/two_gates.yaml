# Two gaps in one partition. A partition of cabinets runs across the room from the lower wall
# to the wall of the hallway, with two gaps far apart: "south" near the lower wall and "north"
# near the hallway; the start is in the middle of the west half, the goal in the middle of the
# east half, and the hallway above the room joins doors at its two far ends. The camera has a
# shorter range than the default (5 m; it is informative within about 4 m anyway).
# Shows: the candidates form two clusters, one in front of each gap, in opposite directions
# from the start, so the FSS splits into clusters and, under the strict consistency criterion,
# nothing but standing still may be consistent until one gap is ruled out.
world2d:
  boundary: [[0.0, 0.0], [16.0, 0.0], [16.0, 16.0], [0.0, 16.0]]
  obstacles:
    - [[1.5, 14.0], [14.5, 14.0], [14.5, 14.2], [1.5, 14.2]]   # the wall between room and hallway
    - [[7.7, 0.0], [8.3, 0.0], [8.3, 1.0], [7.7, 1.0]]         # the partition, below "south"
    - [[7.7, 1.9], [8.3, 1.9], [8.3, 12.1], [7.7, 12.1]]       # between the gaps
    - [[7.7, 13.0], [8.3, 13.0], [8.3, 14.0], [7.7, 14.0]]     # above "north"
    - [[4.0, 9.0], [5.0, 9.0], [5.0, 10.0], [4.0, 10.0]]       # a pillar in the west half
  start: [2.0, 7.0]
  goal: [14.0, 7.0]
  gates:
    - name: south
      jambs: [[8.0, 1.0], [8.0, 1.9]]
      p_passable: 0.4
      sigma0: 0.2
    - name: north
      jambs: [[8.0, 13.0], [8.0, 12.1]]
      p_passable: 0.6
      sigma0: 0.2
  robot_width: 0.7
  v_max: 0.5
  t_obs: 2.0
  k: 2.0
  vision: {a: 0.01, n: 2.0, d_exact: 0.5, range: 5.0, max_angle_deg: 80.0}
