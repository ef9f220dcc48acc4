# cloth_sr_node parameters (private namespace).
# model: the super-resolution model (models/<scene>_sr.h5, gp train-sr). Required (set by cloth_sr.launch).
# threads: LibTorch threads for the network, >= 1 (a second did not help at 32 x 32: docs/bench/sr_flag.csv
#   was measured at 1).
threads: 1
# max_gap_s: a longer gap between coarse frames restarts the window [s], > 0 (the stream is 30 Hz: 0.033 s).
max_gap_s: 0.25
# smoothing_iterations: passes of feature-preserving smoothing of the fine mesh, >= 0 (0: the network's output
#   as it is; docs/bench/sr_flag.csv has the error both ways: rows sr and sr_smoothed).
smoothing_iterations: 0
# smoothing_sigma_m: heights above the tangent plane beyond about 2 sigma count as folds and are kept [m], > 0.
smoothing_sigma_m: 0.004
# marker_max_rate_hz: markers at most this often [Hz]; 0 = every frame. Range >= 0.
marker_max_rate_hz: 30.0
# cloth_rgba: marker colour in [0, 1].
cloth_rgba: [0.85, 0.35, 0.2, 1.0]
# display_offset_m: the marker's shift in the mesh's frame (REP-103, z up) [m], so rviz shows the coarse and the
#   fine cloth side by side. /cloth/mesh is never shifted.
display_offset_m: [0.0, -1.8, 0.0]
