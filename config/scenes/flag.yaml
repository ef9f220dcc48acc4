# A flag pinned to a pole (x = 0, along y) in gusty wind. Frame: y up, metres.
kind: flag
material: cotton
fps: 30            # frames per second of the output [Hz]
substeps: 20            # XPBD substeps per frame (the quality knob)
stretch_iterations: 1   # stretch sweeps per substep (lambda accumulated)
grid: [32, 32]     # vertices along the width and the height (gp simulate --resolution overrides)
size_m: [1.5, 1.0] # width (away from the pole) and height [m]
wind_mean_m_s: [6.0, 0.0, 1.0]   # mean wind [m/s]
gust_amplitude_m_s: 3.0          # gusts along the mean direction [m/s]
gust_period_s: 2.0               # typical gust period [s]
seed: 0                          # gust phases
