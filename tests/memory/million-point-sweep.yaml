# A real sweep of 10^6 points for measuring the sweep's memory (tests/memory/sweep-peak-rss.sh):
# 100 kp x 100 ki x 100 A_cop (cop_x and cop_y tied) on the one-step 0.185 m scene of Fig. 4,
# 0.5 s of simulation a run. Nobody runs it to the end; it is started, interrupted and resumed.
name: million-point-sweep
scene:
  num_steps: 1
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
simulation:
  duration_s: 0.5
sweep:
  mode: grid
  parameters:
    stabilizer.dcm.kp: "linspace(1, 20, 100)"
    stabilizer.dcm.ki: "linspace(0, 40, 100)"
    stabilizer.admittance.cop_x+stabilizer.admittance.cop_y: "linspace(0.001, 0.02, 100)"
