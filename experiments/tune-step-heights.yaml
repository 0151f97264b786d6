# Tunes the DCM gains (kp, ki, kz in their default bounds, log scale) for the mean DCM tracking
# error over three rises of the paper's staircase at the paper's timing, a fall counting 1 m more:
#   stairlab tune experiments/tune-step-heights.yaml --db results/tune-step-heights.db --jobs 1
name: tune-step-heights
robot:
  urdf: assets/hrp4/hrp4.urdf
  half_sitting: assets/hrp4/half_sitting.yaml
scene: assets/scenes/airbus-staircase.yaml
gait:
  footsteps: stairs
  stair_mode: both_feet_per_tread
  single_support_s: 1.4
  double_support_s: 0.2
  swing_height_m: 0.24
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default)
tune:
  objective:
    metric: dcm_error_rms_m
    aggregate: mean
    scenes:
      scene.step_height_m: [0.10, 0.15, 0.20]
  fall_penalty: 1.0
  algorithm: LN_BOBYQA
  budget: 12
  seed: 0
