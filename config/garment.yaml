# garment_node parameters (private namespace). Paths may use $(find garment_prediction) in launch files.
# model: the garment predictor; "skinning" (linear blend skinning of the bound garment) is the one available.
model: skinning
# body_model: SMPL-format body model, HDF5 (see include/garment_prediction/core/body_model.h). Required.
# garment: garment mesh in the body's rest pose (OBJ or any format assimp reads). Required.
# body_id: accept only poses with this body_id; empty accepts every pose.
body_id: ""
# frame_id: frame of the published meshes; empty copies the pose message's frame (REP-103, z up).
frame_id: ""
# publish_body: also publish the skinned body as /garment/body_marker (only computed while subscribed).
publish_body: true
# marker_max_rate_hz: markers are for viewing and are heavy (one point per triangle corner); at most this many
#   per second [Hz], 0 = one per pose. /garment/mesh is never throttled. Range >= 0.
marker_max_rate_hz: 30.0
# garment_rgba / body_rgba: marker colours, each in [0, 1].
garment_rgba: [0.85, 0.30, 0.25, 1.0]
body_rgba: [0.75, 0.75, 0.78, 1.0]
# limits: poses outside these are rejected (logged, counted, last good mesh kept).
limits:
  # max_joint_angle_rad: largest axis-angle magnitude per joint [rad], > 0.
  max_joint_angle_rad: 6.2832
  # max_abs_beta: largest |shape coefficient| [unitless], > 0.
  max_abs_beta: 10.0
  # max_abs_trans_m: largest |root translation| per axis [m], > 0.
  max_abs_trans_m: 1000.0
