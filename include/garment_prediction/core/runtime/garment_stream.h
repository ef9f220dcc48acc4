#pragma once
// A stream of body poses in, the garment out: what garment_node does per pose, without ROS. Each pose is validated
// (PoseGate). The first pose of a stream (and of a new body_id) shapes the body; later ones reshape it only when the
// betas move beyond a tolerance (a pose estimator's betas jitter), and only when something is computed from it (a
// pose nobody listens to costs the validation alone). The garment comes from the subgraph GCN or from skinning. The
// GCN's state restarts when the stream does (stamps going back, a gap, a new body_id or shape, a root that jumps);
// from each start the poses give what predictSequence, gp eval's path, gives for them. After the first pose, a pose
// that changes nothing but the pose allocates nothing (tested).

#include <memory>
#include <string>

#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/core/body/pose_gate.h"

namespace gp {

struct GarmentStreamConfig {
  int threads = 1;                ///< threads of the GCN's fused pass, >= 1
  double max_gap_s = 0.25;        ///< a pose later than this after the previous prediction restarts the GCN [s]
  double max_root_jump_m = 0.3;   ///< a root translation step larger than this restarts the GCN state [m]
  /// Betas within this of the body's (largest |difference| over the 10) keep the body's shape: 0.01 changes the
  /// mannequin's stature by about 1 mm. 0 reshapes on any change.
  double betas_tolerance = 0.01;
  /// The GCN's garment pushed out of the body to this clearance (GcnPredictorConfig::body_clearance_m) [m];
  /// < 0: off.
  double body_clearance_m = -1.0;
  /// A body standing still gets its last garment again, not computed (GcnPredictorConfig::reuse_still).
  bool reuse_still = true;
  PoseGateConfig gate;            ///< pose limits, the accepted body_id, the looped-stream rule
};

/// Throws InputError naming the bad field.
void validateGarmentStreamConfig(const GarmentStreamConfig& config);

class GarmentStream {
 public:
  /// `model` null: skinning of `garment`. Otherwise the GCN, which must have been made for `garment`
  /// (checkModelFitsGarment; `garment_name` and `model_name` name the files in its error).
  GarmentStream(std::shared_ptr<const BodyModel> body, const TriangleMesh& garment,
                std::shared_ptr<const GcnModel> model, const GarmentStreamConfig& config,
                const std::string& garment_name = "garment", const std::string& model_name = "model");
  GarmentStream(const GarmentStream&) = delete;
  GarmentStream& operator=(const GarmentStream&) = delete;

  /// Validates a pose; empty if admitted (it becomes the pose predict() uses), else why it was rejected.
  std::string admit(const SmplPose& pose, const std::string& body_id, double stamp_s);

  /// The garment for the last admitted pose (SMPL frame [m]) into V_out, resized only on the first call.
  /// Call after a successful admit(); poses admitted but never predicted (nobody listening) are simply skipped.
  void predict(MatrixX3fR& V_out);

  /// The body posed at the last admitted pose (#body vertices x 3 [m]): with the GCN, the pose opened as the
  /// model opens it (GcnModel::limbs), the body its garment was predicted for.
  void bodyVertices(MatrixX3dR& V_out);

  const TriangleMesh& mesh() const { return predictor_ ? predictor_->mesh() : skinner_->restMesh(); }
  const SmplBody& body() const { return *body_; }
  /// The last admitted pose; its betas are the body's once predict() or bodyVertices() ran.
  const SmplPose& pose() const { return pose_; }
  bool usesGcn() const { return predictor_ != nullptr; }

  // Counters since construction.
  long reshapes() const { return reshapes_; }  ///< shapes the body took: the first pose's (not the template), changes beyond the tolerance
  long restarts() const { return restarts_; }            ///< GCN state restarts after the first pose
  long fallbacks() const { return fallbacks_; }          ///< GCN predictions rejected (skinned garment shown)
  /// Predictions that were the last one's garment, not computed: a body standing still (GcnPredictorConfig::reuse_still).
  long reused() const { return predictor_ ? predictor_->reused() : 0; }
  const std::string& lastRestart() const { return last_restart_; }

 private:
  /// Reshapes the body if the pose's betas left the tolerance, then gives the pose the body's betas.
  void updateShape();

  GarmentStreamConfig config_;
  PoseGate gate_;
  std::unique_ptr<SmplBody> body_;
  std::unique_ptr<GarmentSkinner> skinner_;    ///< skinning
  std::unique_ptr<GcnPredictor> predictor_;   ///< the GCN
  SmplPose pose_;
  SmplPose body_pose_;         ///< the body's pose for pose_ (opened with the GCN), once body_pose_ready_
  bool body_pose_ready_ = false;
  std::string body_id_;
  double stamp_s_ = 0.0;
  // The last pose predicted: what a restart is judged against.
  bool have_last_ = false, reshaped_ = false;
  bool shaped_ = false;  ///< the body has taken a pose's betas (the first pose's exactly)
  double last_stamp_s_ = 0.0;
  std::string last_body_id_;
  Eigen::Vector3d last_trans_m_ = Eigen::Vector3d::Zero();
  long reshapes_ = 0, restarts_ = 0, fallbacks_ = 0;
  std::string last_restart_;
};

}  // namespace gp
