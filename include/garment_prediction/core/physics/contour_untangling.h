#pragma once
// Self-intersections undone by shortening their contour (intersection contour minimisation, Volino and
// Magnenat-Thalmann 2006). For each edge through a face, the direction that shortens the contour where the edge's
// faces meet the pierced one: G = R - 2 (E . R) / (E . N) N, with E the edge's direction, N the pierced face's
// normal and R their faces' line of intersection turned into the edge's face, averaged over the edge's faces. The
// edge's vertices move along G and the face's against it, each by at most a step per round. It does what the
// solver's contact cannot: a contact pair takes its side from where its vertices are, so layers that crossed (in a
// pinch between body parts, where held cloth does not feel the other layer) stay crossed without it.

#include <vector>

#include "garment_prediction/core/physics/edge_face_crossings.h"

namespace gp {

struct UntangleConfig {
  int rounds = 4;          ///< detection-and-move rounds, > 0 (fewer when nothing crosses)
  double step_m = 0.0005;  ///< the most a vertex moves in a round [m], > 0
  int threads = 1;         ///< for the first round's whole search (the result does not depend on it)
};

/// X (#V x 3 [m]) moved as above for up to config.rounds rounds, each after finding the crossings anew (over the
/// whole mesh in the first, then where the last round moved vertices: EdgeFaceCrossings::update); vertices
/// whose `fixed` entry (if given, one per vertex) is non-zero stay. Returns the crossings of the first round (0: X
/// untouched). Throws InputError on a size mismatch or a setting out of range.
int untangleCrossings(MatrixX3dR& X, EdgeFaceCrossings& crossings, const UntangleConfig& config,
                      const std::vector<char>* fixed = nullptr);

}  // namespace gp
