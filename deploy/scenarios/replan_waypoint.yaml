# replan_waypoint.yaml — the paper's Section VI-B, Fig. 5c: replanning condition (iii).
#
# What it shows: the informative planner, blind to the unknown obstacle, lays its lattice
# waypoints along the straight corridor towards object 1. When the range scanner senses the
# obstacle, the next waypoint w(k+1) lies inside it; the controller replans with the sensed
# obstacle on the map and gets valid waypoints around it.
#
# Why this geometry: two known walls make a 4 m wide corridor from the start (west) towards the
# object (east); the shortest informative path runs along its centre line y = 5 until it enters
# the object's sensing region (3 m around the prior mean, x >= 5.4). An unknown convex octagon of
# radius 1 m sits on that line at x = 5, so waypoints at lattice step 0.5 m fall inside it, and
# 1 m gaps on either side leave a way around. Its west face is 3.5 m from the start, beyond the
# 3 m range, so the first plan is made before it is sensed; the robot meets it (and the waypoint
# inside it) before reaching any viewpoint, so (iii) fires ahead of (i). The prior mean is 0.14 m
# off (below eps_mu, so not (ii)).
name: replan_waypoint
description: >-
  Section VI-B (iii): an unknown octagon covers the corridor where the planner puts its
  waypoints; once it is sensed the next waypoint is inside it and a replan is triggered.

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [0.5, 5.0, 0.0]

sensor:
  range: 3.0
  fov: 6.283185307179586
  rays: 101
  noise_fraction: 0.05
  noise_floor: 0.01

workspace:
  boundary: [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
  known:
    - name: wall_north
      vertices: [[0.0, 7.0], [6.0, 7.0], [6.0, 7.3], [0.0, 7.3]]
    - name: wall_south
      vertices: [[0.0, 2.7], [6.0, 2.7], [6.0, 3.0], [0.0, 3.0]]

regions:
  - name: r1
    polygon: [[7.75, 1.0], [9.25, 1.0], [9.25, 2.5], [7.75, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [8.4, 5.1]
      covariance: [[0.5, 0.0], [0.0, 0.5]]

task: F(grasp_1 && F release_1_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [8.5, 5.0]
  unknown_obstacles:
    # Regular octagon, centre (5, 5), circumradius 1.0.
    - name: octagon
      polygon: [[6.0, 5.0], [5.707, 5.707], [5.0, 6.0], [4.293, 5.707], [4.0, 5.0],
                [4.293, 4.293], [5.0, 4.0], [5.707, 4.293]]
