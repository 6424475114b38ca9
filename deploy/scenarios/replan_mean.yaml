# replan_mean.yaml — the paper's Section VI-B, Fig. 5b: replanning condition (ii).
#
# What it shows: the prior mean of object 1 is 1.2 m from the truth, far beyond eps_mu = 0.3 m.
# The informative planner computes mu_offline from measurements it simulates at the prior mean;
# online the camera sees the object where it really is, the Kalman filter pulls mu_online towards
# the truth, ||mu_online - mu_offline|| > eps_mu, and the controller replans before it tries an
# unsafe grasp at the wrong place.
#
# Why this geometry: the truth is 1.2 m from the mean on the straight line from the start to the
# mean, so every viewpoint within the 3 m sensing range of the mean on the robot's side is closer
# still to the truth, and no obstacle stands between them: the object is seen on the planned path
# itself, before any planned viewpoint, and det Sigma_online stays below the plan's. The only unknown obstacle is a
# small disk off to the west, away from the line of sight, and the known wall only shapes the
# approach; neither hides the object, so condition (i) does not fire first.
name: replan_mean
description: >-
  Section VI-B (ii): the prior mean is 1.2 m off; the object is seen from the planned path and
  the online mean drifts beyond eps_mu from the planned one, so a replan is triggered.

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [1.5, 1.5, 0.7853981633974483]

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
      vertices: [[4.5, 0.0], [4.8, 0.0], [4.8, 2.5], [4.5, 2.5]]

regions:
  - name: r1
    polygon: [[7.75, 1.0], [9.25, 1.0], [9.25, 2.5], [7.75, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [6.0, 6.0]
      covariance: [[0.4, 0.0], [0.0, 0.4]]

task: F(grasp_1 && F release_1_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [5.15, 5.15]
  unknown_obstacles:
    - name: pillar
      disk: {center: [2.0, 7.0], radius: 0.4}
