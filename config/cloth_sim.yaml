# cloth_sim_node parameters (private namespace).
# scene: scene file (config/scenes/*.yaml). Required (set by the launch files).
# package_dir: directory that relative paths in the scene are resolved against. Required (set by launch).
# The solver's quality (garment.launch sets the live one: the shipped garment scenes are the truth's setting).
# method: xpbd, projective, vbd or newton; "" keeps the scene's.
method: ""
# substeps: substeps per frame; 0 keeps the scene's. Range >= 0.
substeps: 0
# stretch_iterations: sweeps (XPBD, VBD) or iterations per substep; 0 keeps the scene's. Range >= 0.
stretch_iterations: 0
# resolution: grid scenes only, N x N vertices; 0 keeps the scene's. Range 0 or >= 2.
resolution: 0
# garment: garment scenes, the live garment's OBJ (absolute or relative to package_dir); "" keeps the scene's.
garment: ""
# drive_from_topic: garment scenes follow /smpl_pose instead of the scene's own motion, played in simulated time
# (each step one frame of the stream later; a slow step makes the output lag, it does not speed the motion up).
drive_from_topic: false
# max_lag_s: driven from the topic, behind the newest pose by more than this the garment restarts at rest there
# (diagnostics count it) [s]. Range > 0.
max_lag_s: 1.0
# frame_id: frame of the published meshes (REP-103, z up).
frame_id: world
# marker_max_rate_hz: markers at most this often [Hz]; 0 = every frame. Range >= 0.
marker_max_rate_hz: 30.0
# cloth_rgba / body_rgba: marker colours in [0, 1].
cloth_rgba: [0.2, 0.45, 0.85, 1.0]
body_rgba: [0.75, 0.75, 0.78, 1.0]
# body_id: garment scenes driven by /smpl_pose accept only this body_id; empty accepts every pose.
body_id: ""
# limits: driven poses outside these are rejected (logged, counted; the simulation keeps the last good pose).
limits:
  max_joint_angle_rad: 6.2832   # largest axis-angle magnitude per joint [rad], > 0
  max_abs_beta: 10.0            # largest |shape coefficient|, > 0
  max_abs_trans_m: 1000.0       # largest |root translation| per axis [m], > 0
