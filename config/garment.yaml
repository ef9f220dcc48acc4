# garment_node parameters (private namespace). Paths may use $(find garment_prediction) in launch files.
# model: the garment predictor: "gcn" (the subgraph GCN on the garment's multi-precision mesh, needs gcn_model) or
#   "skinning" (linear blend skinning of the bound garment).
model: gcn
# gcn_model: the trained model for this garment (models/<garment>_gcn.h5, made by gp train-gcn); a model made for
#   another garment is refused at start with an error naming both. Required for model gcn.
# threads: threads of the GCN's fused pass at most, >= 1; with 2 the pass runs on one thread whenever that is
#   faster (another process busy on a core): long sleeves 2.9 ms idle against 4.5 on one, 5.4 with a core busy
#   against 5.2 (docs/bench/gcn_long_sleeves_threads.csv; README).
threads: 2
# body_clearance_m: the GCN's garment is pushed out of the body to this clearance (vertices inside it or nearer its
#   surface move along its normal; those pinched between two touching parts stay) [m]; < 0 turns it off.
body_clearance_m: -1.0
# max_gap_s: a pose arriving later than this after the previous one restarts the GCN's state from the skinned
#   garment [s], > 0.
max_gap_s: 0.25
# max_root_jump_m: a root translation step larger than this between poses (a teleport) restarts the state [m], > 0.
max_root_jump_m: 0.3
# betas_tolerance: betas within this of the body's current ones (largest |difference|) keep the body's shape, so a
#   pose estimator's betas noise does not reshape the body every frame (0.01 is about 1 mm of stature); >= 0,
#   0 reshapes on any change. A reshape restarts the GCN's state.
betas_tolerance: 0.01
# restart_after_backward: a pose older than the previous one is rejected; this many in a row (a rosbag loop, a
#   restarted source) start a new stream: the last is accepted and the GCN state restarts. >= 1.
restart_after_backward: 3
# body_model: SMPL-format body model, HDF5 (see include/garment_prediction/core/body/body_model.h). Required.
# garment: garment mesh in the body's rest pose (OBJ or any format assimp reads). Required.
# body_id: accept only poses with this body_id; empty accepts every pose.
body_id: ""
# max_bodies: body_ids served at once (a multi-person pose estimator's one topic), >= 1. 1: one garment state, a new
#   body_id restarts it, the mesh on garment/mesh. More: each body_id its own state (shape, GCN state), its mesh on
#   garment/body_<id>/mesh (characters other than letters, digits and _ in the id become _), its markers on the
#   marker topics in the namespace body_<id>/; a pose of a body past max_bodies is rejected and counted.
max_bodies: 1
# pose_queue: poses queued while one is computed, >= 1. Few for live input (the newest pose wins, older queued ones
#   are dropped); a bag replayed faster than the node computes needs room for all of it (garment.launch
#   pose_queue:=100000 with rosbag play -r 4: every pose, in order, docs/nodes.md).
pose_queue: 16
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
