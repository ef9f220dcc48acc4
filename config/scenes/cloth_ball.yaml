# A square sheet falling onto a ball resting on the floor (y = 0). Frame: y up, metres.
kind: cloth_ball
material: cotton
fps: 30
substeps: 20
stretch_iterations: 1
grid: [32, 32]
size_m: [1.2, 1.2]
drop_height_m: 0.9               # sheet height at the start [m]
ball_radius_m: 0.3
ball_center_m: [0.0, 0.3, 0.0]
