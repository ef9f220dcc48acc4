#pragma once
// Cloth scenes (config/scenes/*.yaml): a garment on the mannequin driven by a motion, a flag in gusty wind,
// a sheet falling on a ball, a ball moving through hanging cloth. A scene owns its solver and everything that
// drives it; step() advances one frame. Grid scenes can be built at any resolution, so low- and
// high-resolution runs of the same scene (same material and forcing) exist.

#include <memory>
#include <optional>
#include <string>

#include "garment_prediction/core/body/arm_clearance.h"
#include "garment_prediction/core/physics/cloth_solver.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/motion/motion.h"
#include "garment_prediction/core/motion/procedural_motion.h"

namespace gp {

enum class SceneKind { kGarment, kFlag, kClothBall, kBallThroughCloth };

struct SceneConfig {
  std::string name;                  ///< the scene file's name without extension
  SceneKind kind = SceneKind::kFlag;
  std::string material = "cotton";   ///< preset in materials_path
  std::string materials_path;        ///< config/materials.yaml
  SolverConfig solver;               ///< frame_dt_s from fps, substeps

  // Grid scenes (flag, cloth_ball, ball_through_cloth).
  int grid_x = 32, grid_y = 32;      ///< vertices along width and height, >= 2
  double width_m = 1.5, height_m = 1.0;
  // Flag: pole at x = 0 along y, wind mean plus gusts (sum of sines, seeded).
  Eigen::Vector3d wind_mean_m_s = Eigen::Vector3d(6.0, 0.0, 1.0);
  double gust_amplitude_m_s = 3.0;
  double gust_period_s = 2.0;
  unsigned seed = 0;
  // Balls: radius, centre at the start, velocity (ball_through_cloth moves it).
  double ball_radius_m = 0.25;
  Eigen::Vector3d ball_center_m = Eigen::Vector3d(0.0, 0.25, 0.0);
  Eigen::Vector3d ball_velocity_m_s = Eigen::Vector3d::Zero();
  double drop_height_m = 0.9;        ///< cloth_ball: sheet height above the floor [m]

  // Garment scenes.
  std::string garment_path;          ///< OBJ in the body's rest pose
  std::string body_model_path;       ///< mannequin .h5 (needs primitives for collision)
  std::string motion;                ///< BVH path or procedural:<kind>
  std::string joint_map_path;
  ProceduralConfig procedural;       ///< parameters of a "procedural:<kind>" motion (kind from the name)
  std::optional<Betas> betas;        ///< body shape for every frame; unset: the motion's own
  /// The pre-roll, recorded but neither trained on nor scored (ClothScene::firstMotionFrame): the pose from rest
  /// to the motion's first frame over ramp_s, then held for settle_s, then the motion [s].
  double ramp_s = 1.0;
  double settle_s = 0.0;
  /// The truth's floor (gp bench truth): the garment's start positions (not its rest state) moved by seeded
  /// uniform noise, each vertex at most start_noise_m [m]; 0: none.
  double start_noise_m = 0.0;
  unsigned start_noise_seed = 0;
  /// The garment is graded to the body it is simulated on: bound at the template body (betas 0, the body the
  /// garment was made for) and carried to this shape by the body's displacement (paper eq. 9), so its rest state
  /// (rest lengths, bending rest angles) is the fitted garment's. Off: bound at the target body as it is (a
  /// broader body starts inside a shirt made for the template; sequences made before the fit).
  bool fit_to_body = true;
  /// Every pose's shoulders opened so that the arms keep this gap from the trunk (arm_clearance.h): a lowered arm
  /// of the mannequin sinks into its torso and pinches the cloth between them. The sequence records the opened
  /// poses (the body the cloth met) [m]; 0: the motion as it is.
  double arm_clearance_m = 0.0;
  /// The same for the legs: both hips opened so that the left and right legs keep this gap (a broad body's knees
  /// close on the cloth between them) [m]; 0: as they are.
  double leg_clearance_m = 0.0;
  /// Where in the motion the scene starts (its first frame is the motion's frame nearest this time) [s]: later
  /// windows of one capture. Must be before the motion's end.
  double motion_start_s = 0.0;
  /// The motion from motion_start_s played this many times as fast (motion_variation.h: retimed), in
  /// [kMinMotionSpeed, kMaxMotionSpeed]; 1: as captured.
  double motion_speed = 1.0;
  bool motion_mirrored = false;      ///< the motion mirrored left for right (motion_variation.h: mirrored)
  double pin_band_m = 0.0;           ///< pin garment vertices within this of the garment's top (waistbands) [m]
};

/// Reads a scene file; relative paths in it are resolved against `package_dir`. Throws FileError naming the file
/// and the key (unknown kind, missing field, negative or non-finite values, zero dt).
SceneConfig loadScene(const std::string& path, const std::string& package_dir);

/// The scene file of `config` as it is, overrides included (motion, body shape, the procedural motion's
/// parameters, the solver and its settings; paths absolute): loadScene reads it back into a scene that simulates
/// the same bits. Sequence files store it (cloth_sequence.h), so a run can be repeated from its file alone.
/// Thread counts are left out: results do not depend on them.
std::string sceneToYaml(const SceneConfig& config);

/// A grid of nx x ny vertices spanning width x height in the plane spanned by u and v from `origin`,
/// triangulated with alternating diagonals.
TriangleMesh makeGrid(int nx, int ny, double width_m, double height_m, const Eigen::Vector3d& origin,
                      const Eigen::Vector3d& u, const Eigen::Vector3d& v);

/// Frames of a scene's pre-roll (ramp and hold; 0 but for garments): ClothScene::firstMotionFrame without the scene.
int preRollFrames(const SceneConfig& config);

class ClothScene {
 public:
  explicit ClothScene(const SceneConfig& config);
  ~ClothScene();
  ClothScene(const ClothScene&) = delete;
  ClothScene& operator=(const ClothScene&) = delete;

  /// Advances one frame. Garment scenes follow their motion, or the pose given by drivePose() if one was set.
  void step();
  /// Garment scenes: the body pose at the end of the next step (live driving, e.g. from /smpl_pose). The first
  /// driven pose restarts the garment at rest where that pose stands, and the scene's ramp blends into the live
  /// poses, so the body never jumps inside its garment; so does a pose with `restart` (a new stream, or a
  /// playback that fell behind: PosePlayback).
  void drivePose(const SmplPose& pose, bool restart = false);

  const ClothSolver& solver() const { return *solver_; }
  /// For what the scene does not drive itself (tracking a coarse run, sr_dataset.h).
  ClothSolver& solver() { return *solver_; }
  const SceneConfig& config() const { return config_; }
  /// The cloth at rest as the solver was built on it (its rest lengths and angles; garments: the fitted garment in
  /// the rest pose at the motion's first root placement) [m].
  const TriangleMesh& restMesh() const { return rest_; }
  int frame() const { return frame_; }
  /// Frames of the pre-roll (ramp and hold): the step() that makes frame firstMotionFrame() + 1 is the motion's
  /// first; a sequence's frames from index firstMotionFrame() on are the motion (0 for scenes without a pre-roll).
  int firstMotionFrame() const;
  double timeS() const { return frame_ * config_.solver.frame_dt_s; }
  /// Garment scenes: the body pose of the current frame; nullptr otherwise.
  const SmplPose* bodyPose() const { return config_.kind == SceneKind::kGarment ? &pose_ : nullptr; }
  /// Garment scenes: the posed body (for collision checks and display); nullptr otherwise.
  const SmplBody* body() const { return body_.get(); }
  /// Flag scenes: the wind at time t_s [s] (mean plus seeded gusts) [m/s].
  Eigen::Vector3d windAt(double t_s) const;

 private:
  SmplPose motionPose(int frame) const;
  /// `target` blended from its rest pose (same root) by the ramp at `t_s` seconds after the start.
  SmplPose ramped(const SmplPose& target, double t_s) const;
  void placeGarmentAtRest(const SmplPose& pose);
  /// `pose` with the arms apart from the trunk by config.arm_clearance_m and the legs from each other by
  /// config.leg_clearance_m (each as it is if 0).
  SmplPose openedLimbs(const SmplPose& pose) const;

  SceneConfig config_;
  TriangleMesh rest_;
  std::unique_ptr<ClothSolver> solver_;
  std::unique_ptr<SmplBody> body_;
  std::unique_ptr<GarmentSkinner> skinner_;
  std::shared_ptr<BodyCollider> collider_;
  Motion motion_;
  SmplPose pose_, next_pose_;
  std::optional<SmplPose> driven_;
  int drive_start_frame_ = 0;
  std::vector<double> gust_hz_, gust_phase_;
  MatrixX3fR skinned_;
  MatrixX3dR pin_targets_;
  int frame_ = 0;
};

}  // namespace gp
