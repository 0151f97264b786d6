# Whole-body admittance across step heights: sagittal foot damping A_cop,x x sagittal CoM
# admittance A_com,x around the paper's tuning (0.01, 20), rises 0.10 to 0.22 m (36 runs); the
# lateral gains stay at the paper's values (A_cop,y = 0.01, A_com,y = 10).
#   stairlab sweep experiments/sweep-admittance.yaml --db results/sweep-admittance.db
name: sweep-admittance
scene: assets/scenes/airbus-staircase.yaml
gait:
  footsteps: stairs
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default); see paper-airbus-staircase.yaml
sweep:
  mode: grid
  parameters:
    scene.step_height_m: linspace(0.10, 0.22, 4)
    stabilizer.admittance.cop_x: [0.005, 0.01, 0.02]
    stabilizer.admittance.com_x: [0, 20, 40]
