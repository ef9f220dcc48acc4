# smpl_pose_publisher parameters (private namespace).
# motion: a BVH file, or procedural:walk | procedural:arm_raise | procedural:random. Required (set by launch).
# body_model: body whose joint positions the tf frames follow (HDF5). Required (set by launch).
# joint_map: YAML map from SMPL joints to the BVH's joints (config/joint_maps/cmu.yaml for the CMU files).
# rate_hz: publish rate [Hz]; 0 = the motion's own frame rate (120 Hz for the CMU files), one message per frame.
#   Another rate resamples the motion (rotations slerped). Range >= 0.
rate_hz: 0.0
# speed: playback speed factor (> 0); 1 = real time.
speed: 1.0
# loop: start over at the end of the motion; false stops publishing after the last frame.
loop: true
# frame_id: world frame of the poses and parent of the joint frames.
frame_id: world
# body_id: written into every message.
body_id: ""
# offset_m: added to every pose's root translation, SMPL frame (y up) [m]: bodies side by side (crowd.launch).
offset_m: [0.0, 0.0, 0.0]
# start_at_origin: move the motion so its first root position is over the origin (SMPL x and z; height kept), before
#   offset_m.
start_at_origin: false
# publish_tf / tf_prefix: broadcast the 24 joint frames as <tf_prefix>/<smpl joint name>.
publish_tf: true
tf_prefix: smpl
# start_delay_s: wait before the first pose so subscribers can connect [s], >= 0.
start_delay_s: 0.5
# procedural: parameters of the procedural motions.
procedural:
  fps: 30.0          # frame rate of the generated motion [Hz]
  duration_s: 20.0   # length before it loops [s]
  cycle_s: 1.1       # stride / arm-raise period [s]
  intensity: 1.0     # amplitude scale, 0..1.5
  seed: 0            # random motion only
