# An indexed triangle mesh.
# stamp: copied from the input that produced the mesh; frame_id: frame of the vertices (REP-103, z up).
std_msgs/Header header
# Vertex positions [m] in header.frame_id.
geometry_msgs/Point32[] vertices
# Vertex indices, 3 per triangle, counter-clockwise seen from outside.
uint32[] triangles
# Optional per-vertex scalar (e.g. deformation level); empty, or one value per vertex.
float32[] values
