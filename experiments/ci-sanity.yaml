# CI sanity sweep: the paper's tuning and its neighbours on two rises of a two-step staircase
# (12 short runs, about a minute on 2 cores). .ci/run checks by SQL that the paper's tuning
# (kp = 5, ki = 20) climbed both heights.
name: ci-sanity
scene:
  file: assets/scenes/airbus-staircase.yaml
  num_steps: 2
gait:
  footsteps: stairs
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default); see paper-airbus-staircase.yaml
simulation:
  duration_s: 8.0        # the 7.4 s plan and 0.6 s on the landing
sweep:
  mode: grid
  parameters:
    scene.step_height_m: [0.12, 0.185]
    stabilizer.dcm.kp: [4, 5, 6]
    stabilizer.dcm.ki: [10, 20]
