# Reproduces Fig. 4 of the paper (Caron et al., ICRA 2019, Sec. III-C): one 18.5 cm step climbed
# without (A_com = 0, 0) and with (A_com = 20, 10) CoM admittance control, foot damping active in
# both. The defaults below are the paper's gains (20, 10); the sweep adds the run without.
name: paper-fig4-com-admittance
scene:
  num_steps: 1               # a single tread, which is also the landing
  step_height_m: 0.185
  step_length_m: 0.24
  first_riser_x_m: 0.12
  landing_length_m: 1.0
gait:
  footsteps: stairs
  stair_mode: both_feet_per_tread
  single_support_s: 1.4
  double_support_s: 0.2
  swing_height_m: 0.24
stabilizer:
  ik:
    # The paper's code's pelvis-upright weight (the default; the paper's text prints 10, with
    # which the IK leans the root link back on stairs: README, "The controller").
    pelvis_weight: 100
  admittance:
    com_x: 20
    com_y: 10
# Read by the sweep runner: run i takes the i-th value of every list (zip mode), so
# run 0 is (com_x, com_y) = (0, 0), run 1 is (20, 10).
sweep:
  mode: zip
  parameters:
    stabilizer.admittance.com_x: [0, 20]
    stabilizer.admittance.com_y: [0, 10]
