# sequence_player: plays a sequence file (gp simulate / gp multiprecision) on <ns>/mesh and <ns>/marker.
frame_id: world                      # frame of the published meshes
speed: 1.0                           # playback speed relative to the file's fps, > 0
hold_frame: -1                       # >= 0: show only this frame; -1: play in a loop
low_rgba: [0.24, 0.43, 0.86, 1.0]    # colour of low-deformation vertices (multi-precision files), RGBA in [0, 1]
medium_rgba: [0.78, 0.78, 0.78, 1.0] # medium
high_rgba: [0.88, 0.24, 0.18, 1.0]   # high
cloth_rgba: [0.2, 0.45, 0.85, 1.0]   # files without region labels
body_model: ""                       # a body model (.h5): with a file that has poses, <ns>/body_marker shows it posed
body_rgba: [0.75, 0.75, 0.78, 1.0]   # its colour
