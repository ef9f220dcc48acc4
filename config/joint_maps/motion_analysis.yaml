# SMPL joint -> joint of the Motion Analysis / Biovision BVH skeleton (Hips, Ab, Chest, Neck, Head, LeftCollar,
# LeftShoulder, LeftElbow, LeftWrist, LeftHip, LeftKnee, LeftAnkle, LeftToes and the right side; as in Debian's
# assimp-testmodels: /usr/share/assimp/models/BVH/Boxing_Toes.bvh; rest pose a T-pose, lengths in centimetres). It
# has no spine3 and no hand joints: the chest drives spine2 and spine3 (its rotation split over the two); the hands
# are left out and follow the wrists.
scale_m_per_unit: auto
up_axis: y
joints:
  pelvis: Hips
  left_hip: LeftHip
  right_hip: RightHip
  spine1: Ab
  left_knee: LeftKnee
  right_knee: RightKnee
  spine2: Chest
  left_ankle: LeftAnkle
  right_ankle: RightAnkle
  spine3: Chest
  left_foot: LeftToes
  right_foot: RightToes
  neck: Neck
  left_collar: LeftCollar
  right_collar: RightCollar
  head: Head
  left_shoulder: LeftShoulder
  right_shoulder: RightShoulder
  left_elbow: LeftElbow
  right_elbow: RightElbow
  left_wrist: LeftWrist
  right_wrist: RightWrist
  left_hand: ~
  right_hand: ~
