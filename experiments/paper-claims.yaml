# Issue 10 §4: the data `stairlab report` needs to answer the paper's claims, on the two-step
# Airbus staircase (rise 0.185 m, run 0.24 m) at the paper's timing (SS 1.4 s, DS 0.2 s, apex
# 0.24 m) with the paper's gains except where an axis varies them. Sensor noise is on (about the
# realistic plant's F/T and IMU noise) so that seed replicates differ on the ideal plant too.
# This file's sweep is the kp x A_cop stability boundary (kp 5 to 320 by doublings x A_cop 0.005,
# 0.01, 0.02 with cop_x = cop_y, zip mode: 21 runs at 0.185 m);
# scripts/paper-claims.sh adds, on the command line and into the same database, A_com on/off
# with 4 seed replicates at 4 rises (32 runs), kp x ki at 5 rises (45 runs) and the rises 0.23 and
# 0.235 m under the 0.24 m swing apex (8 runs), then the report (101 distinct runs, about 4 min at --jobs 1):
#   scripts/paper-claims.sh results/paper-claims.db results/paper-claims-report
name: paper-claims
scene:
  file: assets/scenes/airbus-staircase.yaml
  num_steps: 2
gait:
  footsteps: stairs
simulation:
  duration_s: 8.0               # the 7.4 s plan and 0.6 s on the landing
  force_noise_n: 0.5
  torque_noise_nm: 0.02
  gyro_noise_rad_s: 0.003
  accelerometer_noise_m_s2: 0.02
  imu_orientation_noise_rad: 0.001
sweep:
  mode: zip
  parameters:
    stabilizer.dcm.kp:            [5, 5, 5, 10, 10, 10, 20, 20, 20, 40, 40, 40, 80, 80, 80, 160, 160, 160, 320, 320, 320]
    stabilizer.admittance.cop_x:  [0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02]
    stabilizer.admittance.cop_y:  [0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02, 0.005, 0.01, 0.02]
