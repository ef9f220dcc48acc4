#pragma once
// Internal to ClothSolver: the rest mesh's constraints (cloth_solver.h) and the order every method visits them in.

#include <vector>

#include "cloth_state.h"

namespace gp {

/// Every edge of `rest` as a stretch constraint, and a bending stencil on every interior edge whose two faces have
/// an area (none if the material does not bend). Throws InputError naming an edge of more than two faces by its
/// vertices' names (name_of[v]; v itself if null).
void buildConstraints(const TriangleMesh& rest, const ClothMaterial& material, std::vector<ClothEdge>& edges,
                      std::vector<ClothBend>& bends, const std::vector<int>* name_of = nullptr);

/// Orders state.edges and state.bends from where the cloth is held (its pins, else its top) outwards, in the two
/// halves that run on two threads (ClothState::edge_part_begin); depends only on the rest positions and the pins.
void orderConstraints(ClothState& state);

}  // namespace gp
