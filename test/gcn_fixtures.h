#pragma once
// Meshes, poses and models the GCN tests share (test_gcn.cpp, test_gcn_predictor.cpp, test_bench.cpp,
// test_dataset.cpp).

#include <random>
#include <vector>

#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/learn/gcn/subgraph_sampler.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/motion/procedural_motion.h"
#include "test_util.h"

inline gp::GarmentGraph graphOf(const gp::TriangleMesh& mesh) {
  const gp::SmplBody body(gp_test::mannequin());
  return gp::buildGarmentGraph(mesh, body.restJoints(), body.model().parents);
}

/// A small sheet in front of the mannequin's chest, in the body's rest pose.
inline gp::TriangleMesh chestSheet(int n) {
  return gp::makeGrid(n, n, 0.3, 0.3, Eigen::Vector3d(-0.15, 1.05, 0.16), Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d::UnitY());
}

inline std::vector<gp::SmplPose> walkPoses(int frames, double intensity) {
  gp::ProceduralConfig pc;
  pc.kind = gp::ProceduralKind::kWalk;
  pc.duration_s = frames / pc.fps;
  pc.intensity = intensity;
  gp::Motion m = gp::makeProceduralMotion(pc);
  m.frames.resize(frames);
  return m.frames;
}

inline gp::GcnModel randomModel(const gp::TriangleMesh& mesh, int p, unsigned seed,
                                std::vector<int> history_lags = {}) {
  gp::GcnModelConfig c;
  c.history_lags = std::move(history_lags);
  c.encoder_hidden = 12;
  c.latent = 16;
  c.decoder_hidden = 20;
  c.sampler.size_p = p;
  c.shape_input = true;
  c.vertex_embedding = 4;
  gp::GcnModel m = gp::initGcnModel(c, mesh, gp::sampleSubgraphs(graphOf(mesh), c.sampler), seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.5f, 2.0f);
  for (int i = 0; i < gp::kGcnGarmentFeatures; ++i) {
    m.garment_mean[i] = u(rng) - 1.0f;
    m.garment_scale[i] = u(rng);
  }
  for (int i = 0; i < gp::kGcnJointFeatures; ++i) {
    m.joint_mean[i] = u(rng) - 1.0f;
    m.joint_scale[i] = u(rng);
  }
  for (int i = 0; i < gp::kGcnShapeFeatures; ++i) {
    m.shape_mean[i] = u(rng) - 1.0f;
    m.shape_scale[i] = u(rng);
  }
  for (int i = 0; i < m.history_mean.size(); ++i) {
    m.history_mean[i] = 0.1f * (u(rng) - 1.0f);
    m.history_scale[i] = 5.0f * u(rng);
  }
  m.output_scale = Eigen::Vector3f(0.01f, 0.02f, 0.005f);
  // The decoder's last layer starts small; make it count so differences show.
  m.decoder.back().W *= 10.0f;
  for (auto* stack : {&m.garment_encoder, &m.joint_encoder, &m.pose_encoder, &m.decoder}) {
    for (auto& l : *stack) l.b = Eigen::VectorXf::Random(l.b.size()) * 0.3f;
  }
  return m;
}
