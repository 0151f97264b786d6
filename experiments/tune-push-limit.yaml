# Tunes the DCM gains (kp, ki, kz in their default bounds, log scale) for the largest push the
# paper's staircase climb survives: each evaluation bisects the impulse of a 0.1 s push on the body
# at mid single support on the third tread (the simulation.plant.push_* defaults), forward,
# backward, left and right, on noise seed 0, and the tuning maximises the smallest of the four:
#   stairlab tune experiments/tune-push-limit.yaml --db results/tune-push-limit.db --jobs 2
# (up to 1 + 4 x 6 = 25 runs per evaluation). The same gains on more seeds afterwards:
#   stairlab push-limit experiments/paper-airbus-staircase.yaml stabilizer.dcm.kp=... --seeds 0,1,2 --max-impulse 32 --db ...
name: tune-push-limit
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
    metric: push_impulse_survived_ns
    push_limit:
      directions: [forward, backward, left, right]
      noise_seeds: [0]
      max_impulse_ns: 32
      tolerance_ns: 1
  algorithm: LN_BOBYQA
  budget: 8
  seed: 0
