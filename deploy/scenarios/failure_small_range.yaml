# failure_small_range.yaml — the paper's Section VI-C, Fig. 6 (middle): an extreme prior.
#
# What it shows: the prior mean of object 1 is 3.81 m from the truth (about 5.4 prior standard
# deviations). With a 1.5 m sensing range the robot never comes within range of the real object
# while it follows the informative waypoints around the prior mean, so it gets no measurement
# that could trigger a replan (condition (ii)) and the architecture reports failure.
# failure_large_range.yaml is this file with only sensor.range changed (4.0 m): there the object
# is seen from near the prior mean, a replan is triggered, and the task succeeds (Fig. 6 right).
#
# Why this geometry: the robot starts in the south-west corner and the prior mean is at (7, 7),
# so the robot's route (roughly the diagonal, 3.5 m from the truth) and every viewpoint within
# 1.5 m of the mean stay at least 2.3 m from the true position (3.5, 8.5): out of range for 1.5 m,
# within range for 4 m from the mean and the viewpoints near it (the truth is 3.81 m from it). No obstacle stands between the mean and the truth,
# so visibility is decided by range alone.
#
# executor.negative_information is false here: the paper's filter, for which not seeing the
# object is no information (det Sigma stays the prior's 0.25; "cannot localize" after 3 plans,
# 46 s of sim time, seed 1). With it true (the default elsewhere) each viewpoint that saw nothing
# removes what it saw from the belief; once what is left is a ring around the regions seen (its
# moment-matched mean in the ring's hole), the belief is centred on the most probable point left,
# so each plan looks at another part of the ring (east, north-east, west, north of the mean). The
# run still fails (cannot localize: still replanning after 11 plans, 110 s, seed 1): the truth,
# 3.8 m to the north-west, never comes within the 1.5 m range of those viewpoints.
name: failure_small_range
description: >-
  Section VI-C: prior mean 3.81 m from the truth; with a 1.5 m sensing range the object is never
  seen and the run fails (compare failure_large_range).

robot:
  radius: 0.25
  v_max: 0.4
  omega_max: 1.0
  initial_pose: [1.5, 1.5, 0.7853981633974483]

sensor:
  range: 1.5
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

# The paper's filter: not seeing the object is not information (see the header).
executor:
  negative_information: false

truth:
  objects:
    - id: 1
      position: [3.5, 8.5]
  unknown_obstacles:
    - name: pillar
      disk: {center: [6.0, 3.0], radius: 0.4}
