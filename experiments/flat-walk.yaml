# Walking on flat ground: ten 20 cm steps with the paper's stabilizer, a baseline for the stair
# experiments (the paper's controller walks flat plans before and after the staircase).
name: flat-walk
scene: assets/scenes/flat.yaml
gait:
  footsteps: flat
  num_flat_steps: 10
  step_length_m: 0.2
