# replan_hidden.yaml — the paper's Section VI-B, Fig. 5a: replanning condition (i).
#
# What it shows: the informative planner, which does not know the unknown obstacle, plans
# viewpoints from which it expects to see object 1 and so expects det Sigma_offline to shrink.
# Online the obstacle blocks the line of sight, no measurement arrives, and at a waypoint
# det Sigma_online > det Sigma_offline + eps_sigma: the reactive controller asks for a new plan
# with the obstacle now on the map.
#
# Why this geometry: the robot starts south-west of the object and the object's sensing region
# seen from that side (within 3 m of the prior mean) is where the planner will put its
# viewpoints. A long unknown convex slab lies across the diagonal 1.4 m south-west of the object,
# so it hides the object from every viewpoint on that side. The prior mean is only 0.14 m from the
# truth, well inside eps_mu = 0.3, so condition (ii) cannot fire instead. r1 is south-east, away
# from the slab.
name: replan_hidden
description: >-
  Section VI-B (i): an unknown slab hides object 1 from the planned viewpoints, so the online
  covariance stays larger than the planned one and a replan is triggered.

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
    - name: wall_west
      vertices: [[0.0, 6.0], [2.5, 6.0], [2.5, 6.3], [0.0, 6.3]]

regions:
  - name: r1
    polygon: [[7.75, 1.0], [9.25, 1.0], [9.25, 2.5], [7.75, 2.5]]

objects:
  - id: 1
    radius: 0.25
    prior:
      mean: [6.4, 6.6]
      covariance: [[0.5, 0.0], [0.0, 0.5]]

task: F(grasp_1 && F release_1_r1)

thresholds:
  eps: 1.0e-3
  eps_sigma: 1.0e-3
  eps_mu: 0.3

truth:
  objects:
    - id: 1
      position: [6.5, 6.5]
  unknown_obstacles:
    # Centre (5.3, 5.3), 3.2 m long along (1, -1), 0.6 m thick: perpendicular to the line of
    # sight from the south-west.
    - name: slab
      polygon: [[6.431, 4.169], [6.219, 4.805], [4.805, 6.219], [4.169, 6.431], [4.381, 5.795],
                [5.795, 4.381]]
