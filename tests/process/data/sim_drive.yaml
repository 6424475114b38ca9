# sim_drive.yaml — test scene for the process-level simulator test (tests/process).
# An empty 10 m x 10 m room; the robot starts at (1, 5) facing +x and is driven straight, then on
# an arc. Object 1 lies at (4, 7); the unknown disk "blocker" at (3, 6) hides it from part of
# the straight path, and the 2.5 m range hides it from the start: the camera must report the
# object exactly on the steps where it is both in range and in line of sight.
name: sim_drive
description: Process-level test of rimp-sim (unicycle model, camera visibility).
robot:
  radius: 0.25
  v_max: 0.5
  omega_max: 1.0
  initial_pose: [1.0, 5.0, 0.0]
sensor:
  range: 2.5
  rays: 36
  noise_fraction: 0.05
  noise_floor: 0.01
workspace:
  boundary: [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
regions:
  - name: r1
    polygon: [[8.0, 1.0], [9.0, 1.0], [9.0, 2.0], [8.0, 2.0]]
objects:
  - id: 1
    radius: 0.2
    prior:
      mean: [4.2, 6.8]
      covariance: [[0.3, 0.0], [0.0, 0.3]]
task: F(grasp_1 && F release_1_r1)
sim:
  dt: 0.05
  lockstep_timeout: 5.0
truth:
  objects:
    - id: 1
      position: [4.0, 7.0]
  unknown_obstacles:
    - name: blocker
      disk: {center: [3.0, 6.0], radius: 0.4}
