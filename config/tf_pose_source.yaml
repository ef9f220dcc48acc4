# tf_pose_source parameters (private namespace): a skeleton's frames on tf -> /smpl_pose.
# joint_map: YAML map from SMPL joints to the skeleton's frame names (config/joint_maps/*.yaml). Required (set by launch).
# body_model: body whose rest joints define the T-pose (HDF5). Required (set by launch).
# frame_prefix: prepended to every name in the map to give the tf frame ("actor/" turns Hips into actor/Hips).
frame_prefix: ""
# world_frame: the frame the skeleton's root moves in (a mocap system's origin); rotations are measured in it.
world_frame: world
# up_axis: the world frame's up axis, x | y | z with an optional '-'; "" = the joint map's up_axis (y for BVH).
up_axis: ""
# rest_pose: what the rotations are measured against.
#   zero:  every joint at zero rotation in its parent (the BVH convention; a BVH played on tf, most mocap drivers)
#   first: the first complete snapshot (the subject stands in the T-pose when the node starts; pose estimators)
rest_pose: zero
# rate_hz: poses published at most at this rate [Hz], > 0; each carries the tf stamp of the instant it shows, and an
#   instant is published once (a slower tf publishes fewer poses).
rate_hz: 30.0
# frame_id: header frame of the published poses.
frame_id: world
# body_id: written into every message.
body_id: ""
