# A ball moving through a hanging curtain pinned along its top edge. Frame: y up, metres.
kind: ball_through_cloth
material: silk
fps: 30
substeps: 20
stretch_iterations: 1
grid: [32, 32]
size_m: [1.2, 1.2]
ball_radius_m: 0.2
ball_center_m: [0.0, 1.3, -0.6]   # starts in front of the curtain (z = 0)
ball_velocity_m_s: [0.0, 0.0, 0.6]
