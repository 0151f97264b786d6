# Walking on flat ground: ten 20 cm steps with the paper's stabilizer, a baseline for the stair
# experiments. Flat-ground timing and swing apex are those of the paper's public code for flat
# plans (controller-facts.md: single support 0.7-0.8 s, double support 0.1-0.2 s, apex 0.04 m),
# the chest pitched 0.1 rad as when walking.
name: flat-walk
scene: assets/scenes/flat.yaml
gait:
  footsteps: flat
  num_flat_steps: 10
  flat_step_length_m: 0.2
  single_support_s: 0.8
  double_support_s: 0.2
  swing_height_m: 0.04
  takeoff_offset_left_m: 0
  takeoff_offset_right_m: 0
  takeoff_pitch_left_rad: 0
  takeoff_pitch_right_rad: 0
stabilizer:
  walking:
    chest_pitch_rad: 0.1
