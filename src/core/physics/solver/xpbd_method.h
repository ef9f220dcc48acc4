#pragma once
// Internal to ClothSolver: XPBD with small steps (Macklin et al. 2019; the contract in cloth_solver.h). Per
// substep: the stretch sweeps (lambda accumulated over them), each after the long-range attachments and every other
// one followed by the collisions, the tracking windows, the bending constraints and the collisions once more. The
// halves of the constraints (ClothState::edge_part_begin) run on two threads, those spanning both after them.

#include <vector>

#include "substep_method.h"

namespace gp {

class XpbdMethod final : public SubstepMethod {
 public:
  explicit XpbdMethod(const XpbdConfig& config) : config_(config) {}
  /// The tethers from the pins (Kim et al. 2012).
  void build(const ClothState& state) override;
  void substep(ClothState& state, double h, double u) override;
  bool pushesPinsOutOfBody() const override { return false; }

 private:
  /// Long-range attachment: a free vertex never farther from its nearest pin than the path between them along
  /// the rest cloth.
  struct Tether {
    int vertex, pin;
    double max_m;
  };
  void solveTethers(ClothState& state) const;
  void solveStretch(ClothState& state, double h, int begin, int end);
  void solveBending(ClothState& state, double h, int begin, int end) const;
  void solveCollisions(ClothState& state, double u) const;
  /// Runs work(0) and work(1) (the two halves' constraints) on up to `threads` threads.
  template <typename Work>
  static void inHalves(int threads, const Work& work);

  XpbdConfig config_;
  std::vector<Tether> tethers_;
  Eigen::VectorXd edge_lambda_;  ///< per edge: the substep's accumulated multiplier
};

}  // namespace gp
