# SMPL joint -> joint of the Second Life / Poser BVH skeleton (hip, abdomen, chest, neck, head, lCollar, lShldr,
# lForeArm, lHand, lThigh, lShin, lFoot and the right side; rest pose a T-pose, lengths in inches). It has no spine3,
# no toes and no hand joints: the chest drives spine2 and spine3 (its rotation split over the two); the toes and
# hands are left out and follow the ankles and wrists.
scale_m_per_unit: auto
up_axis: y
joints:
  pelvis: hip
  left_hip: lThigh
  right_hip: rThigh
  spine1: abdomen
  left_knee: lShin
  right_knee: rShin
  spine2: chest
  left_ankle: lFoot
  right_ankle: rFoot
  spine3: chest
  left_foot: ~
  right_foot: ~
  neck: neck
  left_collar: lCollar
  right_collar: rCollar
  head: head
  left_shoulder: lShldr
  right_shoulder: rShldr
  left_elbow: lForeArm
  right_elbow: rForeArm
  left_wrist: lHand
  right_wrist: rHand
  left_hand: ~
  right_hand: ~
