# rotation.yaml — the paper's Section VI-A (Fig. 4): rotate three objects clockwise.
#
# What it shows: a task with three sequenced grasp/release pairs,
#   F(grasp_1 && F release_1_r2) && F(grasp_2 && F release_2_r3) && F(grasp_3 && F release_3_r1),
# where the reactive controller has to enter Fix mode and run DisassembleObject, an action the
# symbolic controller never sees, before it can finish a ReleaseObject.
#
# Why this geometry: the regions are laid out clockwise (r1 north-west, r2 north-east, r3 south)
# and each object starts on the centroid of its own region, which is exactly the release target
# of the object that must move in (the release target is the region centroid). So releasing 1 in
# r2 is blocked by object 2 until 2 is moved out of the way (DisassembleObject(2, x**)), and
# releasing 2 in r3 is blocked by object 3 in the same way. r2 lies in a dead-end bay, closed by a
# known wall to the west and the boundary to the north and east and open only to the south, so
# the blocking object cannot be bypassed from another side. Two known walls from the side
# boundaries and four unknown convex obstacles clutter the middle, as in Fig. 4; the priors are
# 0.3-0.5 m off the truth so each grasp needs informative waypoints first.
name: rotation
description: >-
  Section VI-A: clockwise rotation of three objects (1 -> r2, 2 -> r3, 3 -> r1); every object
  starts on the release target of another, so Fix mode must move objects out of the way.

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [5.0, 5.0, 1.5707963267948966]

sensor:
  range: 3.0
  fov: 6.283185307179586
  rays: 101
  noise_fraction: 0.05
  noise_floor: 0.01

workspace:
  boundary: [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
  known:
    - name: wall_west
      vertices: [[0.0, 4.5], [2.0, 4.5], [2.0, 4.8], [0.0, 4.8]]
    - name: wall_east
      vertices: [[8.5, 4.5], [10.0, 4.5], [10.0, 4.8], [8.5, 4.8]]
    - name: bay_wall
      vertices: [[7.0, 7.0], [7.25, 7.0], [7.25, 10.0], [7.0, 10.0]]

regions:
  - name: r1
    polygon: [[1.0, 7.5], [2.5, 7.5], [2.5, 9.0], [1.0, 9.0]]
  - name: r2
    polygon: [[7.5, 7.5], [9.0, 7.5], [9.0, 9.0], [7.5, 9.0]]
  - name: r3
    polygon: [[4.25, 1.0], [5.75, 1.0], [5.75, 2.5], [4.25, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [2.1, 7.9]
      covariance: [[0.3, 0.05], [0.05, 0.25]]
  - id: 2
    radius: 0.25
    prior:
      mean: [7.9, 7.9]
      covariance: [[0.25, -0.05], [-0.05, 0.3]]
  - id: 3
    radius: 0.25
    prior:
      mean: [5.3, 2.1]
      covariance: [[0.3, 0.0], [0.0, 0.3]]

task: F(grasp_1 && F release_1_r2) && F(grasp_2 && F release_2_r3) && F(grasp_3 && F release_3_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [1.75, 8.25]
    - id: 2
      position: [8.25, 8.25]
    - id: 3
      position: [5.0, 1.75]
  unknown_obstacles:
    - name: rock_nw
      polygon: [[3.2, 6.2], [3.9, 6.0], [4.2, 6.6], [3.6, 7.1]]
    - name: rock_se
      polygon: [[6.8, 2.6], [7.6, 2.7], [7.5, 3.4], [6.9, 3.3]]
    - name: pillar_sw
      disk: {center: [2.8, 3.0], radius: 0.4}
    - name: pillar_ne
      disk: {center: [6.4, 6.2], radius: 0.3}
