# Reproduces the paper's experiment (Caron et al., ICRA 2019, Sec. IV): HRP-4 climbs the Airbus
# factory staircase, five 18.5 cm rises with 24 cm runs, both feet on each tread, with the paper's
# stabilizer gains written out (they are also the defaults).
name: paper-airbus-staircase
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
  swing_height_profile: half_swing   # the paper's code's rest-to-rest law (the default)
stabilizer:
  ik:
    # The paper's code's pelvis-upright weight (the default; the paper's text prints 10, with
    # which the IK leans the root link back on stairs: README, "The controller").
    pelvis_weight: 100
  dcm:
    kp: 5                    # Hz
    ki: 20                   # Hz
    kz: 2                    # Hz, ZMP feedback
    integrator_time_s: 20
  admittance:
    cop_x: 0.01
    cop_y: 0.01
    dfz: 1.0e-4
    com_x: 20
    com_y: 10
simulation:
  control_period_s: 0.005
  duration_s: 0              # 0: the plan's duration + 2 s
  seed: 0
