# CI phenomenon check (issue 18 §3, the paper's code's tuning guide: "larger DCM tracking gains ...
# yielding oscillations for high values", reached at a lower kp when the CoP admittance A_cop is
# larger): on the realistic plant, the two-step 18.5 cm staircase, kp x A_cop (cop_x = cop_y) in
# zip mode, run for noise seeds 0, 1 and 2 (.ci/run: 45 short runs). The onset kp of an A_cop is
# the first kp whose dcm_error_hf_rms_m exceeds 1.5 x that of kp 5 (or that fails); .ci/run checks
# by SQL that on every seed it does not rise with A_cop and is lower at 0.02 than at 0.005.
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
  mode: zip
  parameters:
    stabilizer.dcm.kp:            [5, 5, 5, 10, 10, 10, 20, 20, 20, 30, 30, 30, 45, 45, 45]
    stabilizer.admittance.cop_x:  [0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02]
    stabilizer.admittance.cop_y:  [0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02]
