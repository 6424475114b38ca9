# failure_large_range.yaml — the paper's Section VI-C, Fig. 6 (right): the same extreme prior.
#
# What it shows: identical to failure_small_range.yaml except sensor.range = 4.0 m. The prior
# mean of object 1 is 3.81 m from the truth; from the informative waypoints near the mean the
# real object is within range, the camera sees it, mu_online moves away from mu_offline by more
# than eps_mu, a replan is triggered (condition (ii)), and the task completes.
#
# Why this geometry: the robot starts in the south-west corner and the prior mean is at (7, 7);
# the true position (3.5, 8.5) is 3.5 m from the robot's diagonal route, so within 4 m of it and
# of the viewpoints just south-west of the mean, and no obstacle stands between the mean and the
# truth, so the only difference from the failing run is the sensing range.
name: failure_large_range
description: >-
  Section VI-C: prior mean 3.81 m from the truth; with a 4 m sensing range the object is seen,
  a replan is triggered and the run succeeds (compare failure_small_range).

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [1.5, 1.5, 0.7853981633974483]

sensor:
  range: 4.0
  fov: 6.283185307179586
  rays: 101
  noise_fraction: 0.05
  noise_floor: 0.01

workspace:
  boundary: [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
  known:
    - name: wall_east
      vertices: [[8.0, 3.5], [10.0, 3.5], [10.0, 3.8], [8.0, 3.8]]

regions:
  - name: r1
    polygon: [[7.75, 1.0], [9.25, 1.0], [9.25, 2.5], [7.75, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [7.0, 7.0]
      covariance: [[0.5, 0.0], [0.0, 0.5]]

task: F(grasp_1 && F release_1_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [3.5, 8.5]
  unknown_obstacles:
    - name: pillar
      disk: {center: [6.0, 3.0], radius: 0.4}
