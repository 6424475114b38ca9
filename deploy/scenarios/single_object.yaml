# single_object.yaml — the paper's Fig. 1: grasp one object whose position is uncertain and
# release it in region r1, in a partially known workspace.
#
# What it shows: the whole pipeline on the smallest task, F(grasp_1 && F release_1_r1). The
# informative planner must steer the robot to where it can see object 1 until det Sigma_1 <= eps,
# while the reactive controller avoids obstacles it only discovers on the way.
#
# Why this geometry: two known walls (black in Fig. 1) leave the boundary from the south and from
# the north, so every path from the start (south-west) to the object (north-west) and on to r1
# (south-east) bends around them. The prior mean is 0.5 m from the true position with a wide,
# correlated covariance, so the object has to be looked for, not just driven to. Three unknown
# convex obstacles (grey in Fig. 1: two polygons and a disk) sit on the likely routes, so the
# controller meets them only through the range scanner. A recognizable polygon (an L-shaped
# crate) is identified once any part of it is seen.
name: single_object
description: >-
  Fig. 1: grasp object 1 (uncertain prior, mean 0.5 m from the truth) and release it in r1,
  past two known walls and three unknown convex obstacles.

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [1.0, 1.0, 0.0]

sensor:
  range: 3.0
  fov: 6.283185307179586
  rays: 101
  noise_fraction: 0.05
  noise_floor: 0.01

workspace:
  boundary: [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
  known:
    - name: wall_south
      vertices: [[4.0, 0.0], [4.4, 0.0], [4.4, 4.0], [4.0, 4.0]]
    - name: wall_north
      vertices: [[6.0, 6.0], [6.4, 6.0], [6.4, 10.0], [6.0, 10.0]]

regions:
  - name: r1
    polygon: [[7.75, 1.0], [9.25, 1.0], [9.25, 2.5], [7.75, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [2.8, 7.1]
      covariance: [[0.6, 0.15], [0.15, 0.4]]

task: F(grasp_1 && F release_1_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [2.5, 7.5]
  unknown_obstacles:
    - name: rock_west
      polygon: [[1.6, 3.6], [2.4, 3.5], [2.7, 4.1], [2.1, 4.6], [1.5, 4.2]]
    - name: pillar
      disk: {center: [5.2, 5.0], radius: 0.35}
    - name: rock_east
      polygon: [[7.6, 4.1], [8.5, 4.2], [8.4, 4.9], [7.7, 4.8]]
  recognizable:
    - name: crate
      vertices: [[7.8, 7.4], [9.0, 7.4], [9.0, 7.8], [8.2, 7.8], [8.2, 8.8], [7.8, 8.8]]
