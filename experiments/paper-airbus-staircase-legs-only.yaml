# The paper's staircase with the arms and neck locked at half-sitting (merged into the torso):
# about 3x faster physics for sweeps. Same plan and gains as paper-airbus-staircase.yaml.
name: paper-airbus-staircase-legs-only
robot:
  locked_joints: [NECK_Y, NECK_P, R_SHOULDER_P, R_SHOULDER_R, R_SHOULDER_Y, R_ELBOW_P, R_WRIST_Y,
                  R_WRIST_P, R_WRIST_R, L_SHOULDER_P, L_SHOULDER_R, L_SHOULDER_Y, L_ELBOW_P,
                  L_WRIST_Y, L_WRIST_P, L_WRIST_R]
scene: assets/scenes/airbus-staircase.yaml
gait:
  footsteps: stairs
stabilizer:
  ik:
    pelvis_weight: 100   # the paper's code's (and the default); see paper-airbus-staircase.yaml
