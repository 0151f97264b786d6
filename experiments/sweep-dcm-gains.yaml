# DCM feedback gains across step heights: kp x ki around the paper's tuning (kp = 5 Hz,
# ki = 20 Hz), on the paper's staircase geometry with rises from 0 to 0.22 m (45 runs).
#   stairlab sweep experiments/sweep-dcm-gains.yaml --db results/sweep-dcm-gains.db
#   stairlab query results/sweep-dcm-gains.db "SELECT kp, ki, step_height_m, fell, dcm_error_rms_m FROM results ORDER BY step_height_m, kp, ki"
name: sweep-dcm-gains
scene: assets/scenes/airbus-staircase.yaml
gait:
  footsteps: stairs
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default); see paper-airbus-staircase.yaml
sweep:
  mode: grid
  parameters:
    scene.step_height_m: linspace(0.0, 0.22, 5)
    stabilizer.dcm.kp: [3, 5, 8]
    stabilizer.dcm.ki: [10, 20, 30]
