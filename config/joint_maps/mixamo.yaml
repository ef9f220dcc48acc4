# SMPL joint -> joint of the Mixamo skeleton as exported to BVH (mixamorig:Hips, Spine, Spine1, Spine2, Neck, Head,
# LeftShoulder, LeftArm, LeftForeArm, LeftHand with finger chains, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase; rest
# pose a T-pose, lengths in centimetres). One joint per SMPL joint; the hand's bone points at the middle finger.
scale_m_per_unit: auto
up_axis: y
joints:
  pelvis: mixamorig:Hips
  left_hip: mixamorig:LeftUpLeg
  right_hip: mixamorig:RightUpLeg
  spine1: mixamorig:Spine
  left_knee: mixamorig:LeftLeg
  right_knee: mixamorig:RightLeg
  spine2: mixamorig:Spine1
  left_ankle: mixamorig:LeftFoot
  right_ankle: mixamorig:RightFoot
  spine3: mixamorig:Spine2
  left_foot: mixamorig:LeftToeBase
  right_foot: mixamorig:RightToeBase
  neck: mixamorig:Neck
  left_collar: mixamorig:LeftShoulder
  right_collar: mixamorig:RightShoulder
  head: mixamorig:Head
  left_shoulder: mixamorig:LeftArm
  right_shoulder: mixamorig:RightArm
  left_elbow: mixamorig:LeftForeArm
  right_elbow: mixamorig:RightForeArm
  left_wrist: mixamorig:LeftHand
  right_wrist: mixamorig:RightHand
  left_hand: mixamorig:LeftHandMiddle1
  right_hand: mixamorig:RightHandMiddle1
