# SMPL joint -> joint of the CMU motion-capture skeleton (cgspeed BVH conversion, as in Debian's
# assimp-testmodels: /usr/share/assimp/models/BVH/01_01.bvh, 01_03.bvh).
# scale_m_per_unit: BVH length unit in metres; "auto" matches the hip-knee-ankle leg length of the body.
scale_m_per_unit: auto
joints:
  pelvis: Hips
  left_hip: LeftUpLeg
  right_hip: RightUpLeg
  spine1: LowerBack
  left_knee: LeftLeg
  right_knee: RightLeg
  spine2: Spine
  left_ankle: LeftFoot
  right_ankle: RightFoot
  spine3: Spine1
  left_foot: LeftToeBase
  right_foot: RightToeBase
  neck: Neck1
  left_collar: LeftShoulder
  right_collar: RightShoulder
  head: Head
  left_shoulder: LeftArm
  right_shoulder: RightArm
  left_elbow: LeftForeArm
  right_elbow: RightForeArm
  left_wrist: LeftHand
  right_wrist: RightHand
  left_hand: LFingers
  right_hand: RFingers
