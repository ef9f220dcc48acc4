#pragma once
// The GCN at run time: pose in, garment out, frame after frame, with the network's state (the residual r of
// gcn_features.h) fed back. Skinning, body frames, features and the fused pass (gcn_model.h) on preallocated buffers:
// step() allocates nothing after its first call. A prediction that is not finite or leaves the plausible range falls
// back to the skinned garment for that frame and re-seeds the state from it. Every pose is first opened as the
// model's truth opened its poses (GcnModel::limbs: the arms kept off the torso), so the garment is the one for the
// body the cloth met (GcnPredictorConfig::open_limbs).

#include <memory>
#include <vector>

#include "garment_prediction/core/physics/body_projection.h"
#include "garment_prediction/core/learn/gcn/gcn_forward.h"
#include "garment_prediction/core/util/adaptive_threads.h"

namespace gp {

struct GcnPredictorConfig {
  int threads = 1;                ///< threads of the fused pass at most (OpenMP)
  /// With threads > 1: the fused pass is timed and runs on one thread when that is faster (another process busy on
  /// a core; adaptive_threads.h). The output does not depend on the count.
  bool adapt_threads = true;
  double max_residual_m = 1.0;    ///< |r| of any vertex beyond this rejects the frame [m] (physics reaches 0.6 m)
  /// Predicted vertices inside the body or nearer its surface than this are pushed out along the surface normal
  /// (body_projection.h; vertices pinched between two touching parts are left). The shipped long sleeves alone leave
  /// 5.9 % (validation bodies) to 8.7 % (the template body) of the shirt inside the arms and torso. < 0: off [m].
  double body_clearance_m = -1.0;
  /// Opens every pose by the model's limbs (GcnModel::limbs), as its truth opened the captured poses: on for poses
  /// as a capture or a stream gives them; off for poses that are already the truth's (a sequence's, which gp eval
  /// feeds), since where the truth could not keep an arm off the torso (a boxer's crossed arms) opening them again
  /// would turn the arm further than the truth did.
  bool open_limbs = true;
  /// A model blind to its state (no state channel read, r predicted itself) whose every input of a step equals the
  /// last step's (the same pose, and the frames and lags before it too: a body standing still) returns the last
  /// step's garment without computing it: the same bits, at the cost of a copy (GcnPredictor::reused()).
  bool reuse_still = true;
};

class GcnPredictor {
 public:
  /// `body` must outlive the predictor; the garment is bound at the template and carried to the body's current
  /// shape (garment_skinner.h).
  GcnPredictor(std::shared_ptr<const GcnModel> model, const SmplBody& body, const GcnPredictorConfig& config = {});
  GcnPredictor(const GcnPredictor&) = delete;
  GcnPredictor& operator=(const GcnPredictor&) = delete;

  /// Forgets the state: the next step starts from the skinned garment at `pose` at rest (r = 0, no velocity).
  void reset(const SmplPose& pose);
  /// The start rule of every rollout (predictSequence, garment_node's stream, training's validation): resets at
  /// `pose` and writes the garment there, the skinned garment (r = 0), projected out of the body if that is on.
  void start(const SmplPose& pose, MatrixX3fR& V_out);
  /// Re-anchors on the body after its shape changed (the garment stays bound at the template, garment_skinner.h)
  /// and forgets the state: the next step or start() begins on the new body.
  void refreshShape();

  /// Advances to `pose` and writes the garment (N x 3 [m], SMPL frame) into V_out. Without a state (after
  /// construction or refreshShape()) it resets at `pose` first. Returns false if the prediction was rejected: V_out is then the
  /// skinned garment and the state restarts from it.
  bool step(const SmplPose& pose, MatrixX3fR& V_out);

  const GcnModel& model() const { return *model_; }
  const TriangleMesh& mesh() const { return model_->garment_rest; }
  int numVertices() const { return static_cast<int>(model_->garment_rest.V.rows()); }
  /// The skinned garment of the last step (what a rejected frame falls back to).
  const MatrixX3fR& skinned() const { return frames_[1].skinned_m; }
  /// Vertices the last step pushed out of the body (0 with the projection off).
  int lastProjected() const { return last_projected_; }
  /// Steps since construction that returned the last step's garment (GcnPredictorConfig::reuse_still).
  long reused() const { return reused_; }
  /// Threads the fused pass will run on next.
  int threadsInUse() const { return thread_choice_.threads(); }
  /// The pose of the last start or step as the garment was predicted for it: opened by the model's limbs.
  const SmplPose& lastPose() const { return pose_; }
  /// `pose` as start or step would open it (as it is with open_limbs off or a model without limbs).
  SmplPose opened(const SmplPose& pose) const { return opener_ ? opener_->open(pose) : pose; }

 private:
  std::shared_ptr<const GcnModel> model_;
  GcnPredictorConfig config_;
  GarmentSkinner skinner_;
  GcnWorkspace workspace_;
  AdaptiveThreads thread_choice_;
  MatrixX3fR rest_relative_;
  BodyFrame frames_[3];  ///< t-1, t, t+1
  MatrixX3fR r_cur_, r_prev_, delta_r_;
  MatrixXfR X_garment_, X_joint_;
  /// The joints of the last frames, for the recent-motion features: past_joints_[(step) % size] is the frame of
  /// that step, steps_ counting the frames since the reset (the reset's frame is step 0).
  std::vector<JointsF> past_joints_;
  long steps_ = 0;
  Eigen::VectorXf X_history_;
  std::vector<const JointsF*> history_frames_;
  bool has_state_ = false;
  std::unique_ptr<BodyProjection> projection_;  ///< body_clearance_m >= 0, for the skinner's current shape
  int last_projected_ = 0;

  // A body standing still: the last step's pose as given, how many steps in a row were given it (since the state
  // began), and the garment the last computed step wrote.
  SmplPose last_raw_;
  int repeats_ = 0;
  MatrixX3fR last_out_;
  bool last_ok_ = true;
  long reused_ = 0;
  int still_after_ = -1;  ///< repeats of a pose after which its step reads only that pose; -1: never reused
  /// Counts raw_pose among the poses given in a row; whether a step at it would read only what the last computed
  /// step read.
  bool stillAt(const SmplPose& raw_pose);
  /// The step itself (step() without the reuse).
  bool compute(const SmplPose& raw_pose, MatrixX3fR& V_out);

  SmplPose pose_;                       ///< the last pose, opened
  std::unique_ptr<LimbOpener> opener_;  ///< for the body's current shape; null: poses as they are
  /// The projection and the opener for the body's current shape.
  void makeShapeParts();
  /// pose_ = opened(pose).
  const SmplPose& open(const SmplPose& pose);
  /// reset() at a pose already opened.
  void resetOpened(const SmplPose& pose);
};

/// The GCN over a pose sequence on the predictor's body, as garment_node gives it for the same poses
/// (runtime/garment_stream.h) and gp eval scores it: started at poses[0] (GcnPredictor::start), one step a pose
/// after. out gets a garment per pose (resized); returns the frames whose prediction was rejected (skinned shown).
int predictSequence(GcnPredictor& predictor, const std::vector<SmplPose>& poses, std::vector<MatrixX3fR>& out);

}  // namespace gp
