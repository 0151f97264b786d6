# Issue 9 §3, row 4: a standing push (Choreonoid on HRP-4: DCM gains P = 1, I = 10 return
# underdamped, P = 2, I = 5 better). The robot stands at half-sitting on flat ground (a plan
# without steps, gait.footsteps: stand: ZMP and DCM references constant at the soles' midpoint,
# pressure ratio 0.5) and is pushed forward at the torso, 60 N for 0.1 s (6 N s, about 0.15 m/s on
# 39 kg) at t = 2 s; 9.5 s simulated. Run once per gain pair and plant; overshoot and settling of
# the DCM error come from the trace:
#   stairlab run experiments/phenomena-standing-push.yaml stabilizer.dcm.kp=1 stabilizer.dcm.ki=10 [simulation.plant.model=realistic] --trace results/phenomena/push-p1-i10.csv
#   stairlab run experiments/phenomena-standing-push.yaml stabilizer.dcm.kp=2 stabilizer.dcm.ki=5 [simulation.plant.model=realistic] --trace results/phenomena/push-p2-i5.csv
#   python3 scripts/phenomena_trace.py push results/phenomena/push-*.csv
# No sweep: section, because `stairlab sweep` refuses pushes today (the resolved config it hands
# its children names 'simulation.plant.pushes.0.time_s', which the child does not accept).
name: phenomena-standing-push
scene:
  file: assets/scenes/airbus-staircase.yaml
  num_steps: 0
gait:
  footsteps: stand
simulation:
  duration_s: 9.5
  plant:
    pushes:
      - {time_s: 2.0, duration_s: 0.1, force_x_n: 60, link: torso}
