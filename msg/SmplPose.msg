# One SMPL body configuration.
# stamp: time of the pose; frame_id: the world frame the body's root translation is expressed in.
std_msgs/Header header
# Identifies the body when several share the topic (free text; empty for a single body).
string body_id
# Shape coefficients [unitless, about -3..3], SMPL order.
float32[10] betas
# Axis-angle rotation of each of the 24 SMPL joints relative to its parent [rad], SMPL joint order,
# expressed in SMPL's own body frame (y up, x to the body's left, z forward).
float32[72] pose
# Root translation [m], in SMPL's y-up frame, as SMPL defines it (added to every posed vertex).
float32[3] trans
