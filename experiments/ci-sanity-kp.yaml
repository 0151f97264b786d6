# CI phenomenon check (issue 9 §3, the paper's code's tuning guide: "larger DCM tracking gains ...
# yielding oscillations for high values"): on the realistic plant, kp = 45 tracks the DCM and the
# ZMP worse than the paper's kp = 5 on the two-step 18.5 cm staircase, for every noise seed
# (6 short runs). .ci/run checks it by SQL. On the ideal plant the DCM error falls with kp instead.
name: ci-sanity-kp
scene:
  file: assets/scenes/airbus-staircase.yaml
  num_steps: 2
  step_height_m: 0.185
gait:
  footsteps: stairs
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default)
simulation:
  duration_s: 8.0        # the 7.4 s plan and 0.6 s on the landing
  plant:
    model: realistic
sweep:
  mode: grid
  parameters:
    stabilizer.dcm.kp: [5, 45]
    simulation.noise_seed: [0, 1, 2]
