# HRP-4 half-sitting, the standing posture every run starts from (rad). Knees bent away from the
# singularity, shank and thigh pitch summing to zero so the soles are flat with an upright pelvis,
# arms slightly away from the body; chosen so that the CoM sits over the middle of the feet.
R_HIP_Y: 0.0
R_HIP_R: 0.0
R_HIP_P: -0.38
R_KNEE_P: 0.698
R_ANKLE_P: -0.318
R_ANKLE_R: 0.0
L_HIP_Y: 0.0
L_HIP_R: 0.0
L_HIP_P: -0.38
L_KNEE_P: 0.698
L_ANKLE_P: -0.318
L_ANKLE_R: 0.0
CHEST_P: 0.0
CHEST_Y: 0.0
NECK_Y: 0.0
NECK_P: 0.0
R_SHOULDER_P: 0.0
R_SHOULDER_R: -0.2
R_SHOULDER_Y: 0.0
R_ELBOW_P: -0.5
R_WRIST_Y: 0.0
R_WRIST_P: 0.0
R_WRIST_R: 0.0
L_SHOULDER_P: 0.0
L_SHOULDER_R: 0.2
L_SHOULDER_Y: 0.0
L_ELBOW_P: -0.5
L_WRIST_Y: 0.0
L_WRIST_P: 0.0
L_WRIST_R: 0.0
