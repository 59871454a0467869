# The model page's default 1-D corridor (section 1) drawn in 2-D (section 8's last paragraph).
# Shows: the 2-D machinery reproduces the 1-D world exactly. The corridor is 1.0 m wide (free
# space 0.3 m for W = 0.7), so the only lattice row in it is the axis y = 0; the vision range
# ends at x0 = 0, so the candidates are exactly the 1-D grid x = 0, 0.5, ..., x* = 10. The gate
# is at x_gate = 10.5 on the axis; with d_exact = x_gate - x* = 0.5 its entry is x* and a look
# from x on the axis has noise a (x* - x)^n, as in 1-D. The goal is l_after = 5 m beyond the
# gate. The hallway leaves behind the start: the robot drives back along the axis to the tip of
# the divider (a block under the corridor), round it, along the lower corridor and up to the
# goal, so detour(x) = (x - x0 + l_detour) / v_max. The tip's x, -2.6321188649432443, is what
# makes the hallway from x0 exactly l_detour = 30 m with this library's grown corners (8
# segments per quarter circle); the stretch of the divider just behind the tip is 0.15 m higher
# than the corridor's floor so that the hallway leaves the axis at a corner on the axis itself.
world2d:
  boundary: [[-4.0, -6.5], [17.0, -6.5], [17.0, 0.5], [-4.0, 0.5]]
  obstacles:
    - [[-2.6321188649432443, -0.35], [-2.1321188649432443, -0.35], [-2.1321188649432443, -0.5],
       [13.0, -0.5], [13.0, -5.0], [-2.6321188649432443, -5.0]]   # the divider
  start: [0.0, 0.0]        # x0
  goal: [15.5, 0.0]        # x_gate + l_after
  gates:
    - name: gate
      jambs: [[10.5, -0.5], [10.5, 0.5]]   # across the corridor at x_gate
      p_passable: 0.4
      sigma0: 0.2
  robot_width: 0.7
  v_max: 0.5
  t_obs: 2.0
  k: 2.0
  vision: {a: 0.01, n: 2.0, d_exact: 0.5, range: 10.5, max_angle_deg: 80.0}
