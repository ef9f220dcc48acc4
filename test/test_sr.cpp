// The free-cloth learned path: geometry images (sampling, parameterization, reconstruction, smoothing), the tracking
// that pairs coarse and fine runs, the SR network's shapes and sub-pixel layout, its inference against its training
// graph, its file, training that lowers the loss, and the streaming predictor's window.

#include <cmath>
#include <limits>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/learn/sr/geometry_image.h"
#include "garment_prediction/core/learn/sr/square_parameterization.h"
#include "garment_prediction/core/learn/dataset/sr_dataset.h"
#include "garment_prediction/core/learn/sr/sr_predictor.h"
#include "garment_prediction/core/learn/sr/sr_trainer.h"
#include "sr_network.h"
#include "test_util.h"

namespace {

using gp::MatrixX3fR;

gp::TriangleMesh unitGrid(int n) {
  return gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
}

/// A smooth analytic height field over the unit square [m].
double height(double x, double y) { return 0.08 * std::sin(3.0 * x) * std::cos(2.0 * y); }

TEST(GeometryImage, GridIsItsOwnImagePixelByPixel) {
  // Catches a transposed layout (row = u instead of v) and planes in the wrong order: the flag is 3 x 2, not square.
  const int n = 9;
  gp::TriangleMesh m = gp::makeGrid(n, n, 3.0, 2.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                    Eigen::Vector3d::UnitY());
  for (int i = 0; i < m.V.rows(); ++i) m.V(i, 2) = 0.01 * i;
  const gp::GeometryImageSampler s = gp::makeImageSampler(gp::gridUv(n, n), m.F, n);
  std::vector<float> image;
  gp::sampleImage(s, m.V.cast<float>(), image);
  const MatrixX3fR back = gp::imageVertices(image, n);
  EXPECT_LT((back - m.V.cast<float>()).cwiseAbs().maxCoeff(), 1e-6);
  // Row r = v: pixel (r, c) = vertex r * n + c; its x grows with c, its y with r.
  EXPECT_NEAR(image[0 * n * n + (2 * n + 5)], 3.0 * 5 / (n - 1), 1e-6);
  EXPECT_NEAR(image[1 * n * n + (2 * n + 5)], 2.0 * 2 / (n - 1), 1e-6);
}

TEST(GeometryImage, AuthalicParameterizationHasNoFlipsAndSamplesTheSurface) {
  // A curved patch of an irregular mesh (the grid's uv perturbed, then lifted onto a height field): CGAL's square
  // parameterization must not flip a face, and every pixel must land on the mesh's surface. The sampled points lie
  // on the piecewise-linear mesh, so their distance to the analytic surface is bounded by the mesh's chord error
  // (diameter^2 / 8 times the largest second derivative: 0.11^2 / 8 x 0.9 = 1.4 mm for the jittered triangles);
  // wrong barycentric weights (swapped corners, weights of another face) put points about slope x edge = 12 mm off.
  const int n = 21;
  gp::TriangleMesh m = unitGrid(n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3 / (n - 1), 0.3 / (n - 1));
  for (int j = 1; j + 1 < n; ++j) {
    for (int i = 1; i + 1 < n; ++i) {
      m.V(j * n + i, 0) += jitter(rng);
      m.V(j * n + i, 1) += jitter(rng);
    }
  }
  for (int i = 0; i < m.V.rows(); ++i) m.V(i, 2) = height(m.V(i, 0), m.V(i, 1));
  gp::ParameterizationReport report;
  const gp::MatrixX2dR uv = gp::squareParameterization(m, gp::ParameterizationMethod::kIterativeAuthalic, &report);
  EXPECT_EQ(report.flipped_faces, 0);
  EXPECT_GE(report.l2_stretch, 1.0 - 1e-9);  // Sander's L2 stretch is at least 1
  EXPECT_LT(report.l2_stretch, 1.2);
  gp::ParameterizationReport conformal;
  gp::squareParameterization(m, gp::ParameterizationMethod::kDiscreteConformal, &conformal);
  EXPECT_EQ(conformal.flipped_faces, 0);
  std::printf("square parameterization of the curved patch: iterative authalic L2 stretch %.4f (max %.3f), discrete "
              "conformal %.4f (max %.3f)\n", report.l2_stretch, report.max_stretch, conformal.l2_stretch,
              conformal.max_stretch);
  const gp::GeometryImageSampler s = gp::makeImageSampler(uv, m.F, 64);
  std::vector<float> image;
  gp::sampleImage(s, m.V.cast<float>(), image);
  const MatrixX3fR P = gp::imageVertices(image, 64);
  double worst = 0.0;
  for (int p = 0; p < P.rows(); ++p) worst = std::max(worst, std::abs(P(p, 2) - height(P(p, 0), P(p, 1))));
  EXPECT_LT(worst, 1.5e-3);
  std::printf("sampled surface: worst height error %.3f mm over 64 x 64 pixels\n", 1000.0 * worst);
  // The square's corners are sampled: the image spans the patch.
  EXPECT_LT(P.col(0).minCoeff(), 1e-3);
  EXPECT_GT(P.col(0).maxCoeff(), 1.0 - 1e-3);
}

TEST(GeometryImage, ParameterizationRefusesSeveralBoundaries) {
  gp::TriangleMesh m = unitGrid(5);
  gp::TriangleMesh two = m;
  two.V.conservativeResize(50, 3);
  two.V.bottomRows(25) = m.V.rowwise() + Eigen::RowVector3d(3, 0, 0);
  two.F.conservativeResize(64, 3);
  two.F.bottomRows(32) = m.F.array() + 25;
  try {
    gp::squareParameterization(two, gp::ParameterizationMethod::kIterativeAuthalic);
    FAIL() << "expected InputError";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 boundaries"), std::string::npos) << e.what();
  }
}

TEST(GeometryImage, ReconstructedFacesFaceUpAndSplitAlongThePositiveDiagonal) {
  const int n = 4;
  const gp::MatrixX3iR F = gp::imageFaces(n);
  ASSERT_EQ(F.rows(), 2 * 9);
  const MatrixX3fR V = unitGrid(n).V.cast<float>();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3f a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0.0f) << "face " << f;
  }
  // The first cell's diagonal joins pixel 0 and pixel n + 1 (positive slope in uv).
  EXPECT_TRUE((F.row(0).array() == n + 1).any() && (F.row(1).array() == n + 1).any());
}

TEST(GeometryImage, SmoothingRemovesNoiseAndKeepsFolds) {
  // A flat 30 x 30 sheet with 0.5 mm noise and a 20 mm ridge along one column. The bilateral weights keep the
  // ridge (its neighbours are 20 mm = 5 sigma below it); unweighted, the same filter moves the ridge down by most of
  // its height (what sigma -> infinity does: checked below), which is what a plain Laplacian does to folds.
  const int n = 30;
  gp::TriangleMesh m = gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                    Eigen::Vector3d::UnitY());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const int ridge = 15;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m.V(j * n + i, 2) = (i == ridge ? 0.02 : 0.0) + noise(rng);
  }
  auto rmsAway = [&](const MatrixX3fR& V) {
    double s = 0;
    int k = 0;
    for (int j = 2; j < n - 2; ++j) {
      for (int i = 2; i < n - 2; ++i) {
        if (std::abs(i - ridge) < 3) continue;
        s += V(j * n + i, 2) * V(j * n + i, 2);
        ++k;
      }
    }
    return std::sqrt(s / k);
  };
  auto ridgeHeight = [&](const MatrixX3fR& V) {
    double s = 0;
    for (int j = 2; j < n - 2; ++j) s += V(j * n + ridge, 2);
    return s / (n - 4);
  };
  const MatrixX3fR V0 = m.V.cast<float>();
  gp::FeatureSmoother smoother(m.F, n * n);
  MatrixX3fR V = V0;
  smoother.apply(V, {2, 0.004});
  EXPECT_LT(rmsAway(V), 0.5 * rmsAway(V0));
  EXPECT_GT(ridgeHeight(V), 0.9 * ridgeHeight(V0));
  MatrixX3fR plain = V0;
  smoother.apply(plain, {2, 10.0});
  EXPECT_LT(ridgeHeight(plain), 0.7 * ridgeHeight(V0));
}

TEST(SrTracking, TargetsOfASheetOnTheCoarseSurfaceAreItsWindowAverages) {
  // Coarse and fine grids of one sheet bent by the same smooth map: a fine sheet lying on the coarse surface
  // (sampled at its own uv) meets every target exactly, boundary windows included. Taking the coarse vertex itself as
  // the target (the simpler reading) fails at the border, where the window is cut and its average moves inward.
  const int nc = 6, nf = 21;
  const gp::SrTracking t = gp::makeSrTracking(nc, nf);
  ASSERT_EQ(t.windows.size(), static_cast<size_t>(nc * nc));
  auto bend = [](double u, double v) { return Eigen::RowVector3d(u, 0.3 * v * v + v, 0.2 * u * v); };
  gp::MatrixX3dR C(nc * nc, 3);
  for (int j = 0; j < nc; ++j) {
    for (int i = 0; i < nc; ++i) C.row(j * nc + i) = bend(i / (nc - 1.0), j / (nc - 1.0));
  }
  // The fine sheet on the coarse piecewise-linear surface.
  const gp::GeometryImageSampler on_coarse = gp::makeImageSampler(gp::gridUv(nc, nc), unitGrid(nc).F, nf);
  std::vector<float> image;
  gp::sampleImage(on_coarse, C.cast<float>(), image);
  const gp::MatrixX3dR Ff = gp::imageVertices(image, nf).cast<double>();
  const gp::MatrixX3dR T = t.targets(C);
  double worst = 0.0, worst_vertex = 0.0;
  for (size_t w = 0; w < t.windows.size(); ++w) {
    Eigen::RowVector3d avg = Eigen::RowVector3d::Zero();
    double sum = 0;
    for (size_t k = 0; k < t.windows[w].vertices.size(); ++k) sum += t.windows[w].weights[k];
    for (size_t k = 0; k < t.windows[w].vertices.size(); ++k) {
      avg += (t.windows[w].weights[k] / sum) * Ff.row(t.windows[w].vertices[k]);
    }
    worst = std::max(worst, (avg - T.row(w)).norm());
    worst_vertex = std::max(worst_vertex, (avg - C.row(w)).norm());
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worst_vertex, 1e-2);
}

TEST(SrTracking, AFineRunKeepsTheCoarseRunsWindowsAndFreeItDoesNot) {
  // The flag at 6 x 6 (free) and 16 x 16 (tracking it) for 20 frames: the fine windows end within a few millimetres
  // of their targets (the bending and collision passes after the tracking sweep leave 1.4 mm here), while an
  // untracked fine run is half a metre from them (so the constraint is what holds it).
  gp::SceneConfig base = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), gp_test::sourcePath(""));
  gp::SrDatasetConfig dc;
  dc.coarse_grid = 6;
  dc.fine_grid = 16;
  dc.coarse_substeps = 5;
  dc.fine_substeps = 10;
  dc.frames = 20;
  gp::SrSequenceSpec spec{"t", 7, false};
  const gp::SrPair pair = gp::simulateSrPair(base, spec, dc, true);
  const gp::SrTracking t = gp::makeSrTracking(dc.coarse_grid, dc.fine_grid);
  auto gap = [&](const MatrixX3fR& fine) {
    const gp::MatrixX3dR T = t.targets(pair.coarse.frames.back().cast<double>());
    double worst = 0.0;
    for (size_t w = 0; w < t.windows.size(); ++w) {
      Eigen::RowVector3d avg = Eigen::RowVector3d::Zero();
      double sum = 0;
      for (size_t k = 0; k < t.windows[w].vertices.size(); ++k) sum += t.windows[w].weights[k];
      for (size_t k = 0; k < t.windows[w].vertices.size(); ++k) {
        avg += (t.windows[w].weights[k] / sum) * fine.row(t.windows[w].vertices[k]).cast<double>();
      }
      worst = std::max(worst, (avg - T.row(w)).norm());
    }
    return worst;
  };
  const double tracked = gap(pair.fine.frames.back()), free = gap(pair.fine_free.frames.back());
  std::printf("window gap after 20 frames: tracked %.2f mm, free %.1f mm\n", 1000 * tracked, 1000 * free);
  EXPECT_LT(tracked, 3e-3);
  EXPECT_GT(free, 0.1);
}

gp::SrModelConfig tinyConfig() {
  gp::SrModelConfig c;
  c.features = 8;
  c.blocks = 2;
  c.attention_reduction = 2;
  return c;
}

std::vector<std::vector<float>> randomImages(int count, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.0f, 0.2f);
  std::vector<std::vector<float>> out(count, std::vector<float>(3 * n * n));
  for (auto& im : out) {
    for (float& x : im) x = d(rng);
  }
  return out;
}

TEST(SrModel, OutputIsTheBilinearBaseWhenTheResidualIsZeroAndSubpixelsFollowPixelShuffle) {
  // With the last convolution's weights zero, the output is the base plus its bias laid out by the sub-pixel
  // shuffle: output channel c at pixel (r s + i, q s + j) takes bias c s^2 + i s + j. Catches a base upsampled with
  // other corners (align_corners false), bicubic in place of bilinear, and a reading of the shuffle other than
  // PyTorch's (channel-major, then row, then column).
  const int n = 6, s = 4;
  gp::SrModel model(tinyConfig(), n, 1);
  auto& net = model.impl().net;
  {
    torch::NoGradGuard no_grad;
    net->to_subpixels->weight.zero_();
    for (int k = 0; k < 3 * s * s; ++k) net->to_subpixels->bias[k] = static_cast<float>(k);
  }
  const auto window = randomImages(5, n, 2);
  std::vector<const std::vector<float>*> w;
  for (const auto& im : window) w.push_back(&im);
  std::vector<float> fine;
  model.predict(w, fine);
  const int N = n * s;
  ASSERT_EQ(fine.size(), static_cast<size_t>(3 * N * N));
  const std::vector<float>& ref = window[2];
  const double rs = model.config().residual_scale_m;
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int R = 0; R < N; ++R) {
      for (int Q = 0; Q < N; ++Q) {
        // Bilinear with corners aligned: output pixel R sits at input coordinate R (n - 1) / (N - 1).
        const double y = R * (n - 1.0) / (N - 1), x = Q * (n - 1.0) / (N - 1);
        const int y0 = std::min(static_cast<int>(y), n - 2), x0 = std::min(static_cast<int>(x), n - 2);
        const double fy = y - y0, fx = x - x0;
        auto at = [&](int yy, int xx) { return ref[c * n * n + yy * n + xx]; };
        const double base = (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
                            fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
        const double expected = base + rs * (c * s * s + (R % s) * s + (Q % s));
        worst = std::max(worst, std::abs(fine[c * N * N + R * N + Q] - expected));
      }
    }
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(SrModel, InferenceMatchesTheTrainingGraphAndSurvivesItsFile) {
  // predict() (inference mode, one thread, its own copying into the tensor) against forward() of the training
  // graph on the same window, and the model reloaded from its file against both: catches a window copied in another
  // order, a reference frame off by one, and parameters saved or restored under other names.
  for (bool causal : {false, true}) {
    gp::SrModelConfig c = tinyConfig();
    c.causal = causal;
    const int n = 8;
    gp::SrModel model(c, n, 4);
    const auto window = randomImages(5, n, 9);
    std::vector<const std::vector<float>*> w;
    torch::Tensor x = torch::empty({1, 5, 3, n, n});
    for (int f = 0; f < 5; ++f) {
      w.push_back(&window[f]);
      std::copy(window[f].begin(), window[f].end(), x.data_ptr<float>() + f * 3 * n * n);
    }
    std::vector<float> a, b;
    model.predict(w, a);
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      y = model.impl().net->forward(x).contiguous();
    }
    ASSERT_EQ(static_cast<size_t>(y.numel()), a.size());
    double worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(a[i] - y.data_ptr<float>()[i])));
    EXPECT_LT(worst, 1e-6);
    const std::string path = gp_test::tmpPath(causal ? "sr_causal.h5" : "sr.h5");
    model.save(path);
    const gp::SrModel back = gp::SrModel::load(path);
    EXPECT_EQ(back.config().causal, causal);
    EXPECT_EQ(back.referenceFrame(), causal ? 4 : 2);
    back.predict(w, b);
    worst = 0.0;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(a[i] - b[i])));
    EXPECT_LT(worst, 1e-6);
    // The output belongs to the reference frame: moving the window's other frames changes it, a constant shift of
    // every frame moves the output by the same shift (positions enter relative to the reference's mean).
    auto shifted = window;
    for (auto& im : shifted) {
      for (int p = 0; p < n * n; ++p) im[p] += 0.7f;
    }
    std::vector<const std::vector<float>*> ws;
    for (const auto& im : shifted) ws.push_back(&im);
    model.predict(ws, b);
    worst = 0.0;
    const size_t N2 = a.size() / 3;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(b[i] - a[i] - (i < N2 ? 0.7 : 0.0)));
    EXPECT_LT(worst, 1e-4);
  }
}

TEST(SrModel, MalformedFilesAreRefusedByName) {
  const std::string path = gp_test::tmpPath("sr_model.h5");
  gp::SrModel(tinyConfig(), 8, 1).save(path);
  // The attributes of a model and none of its parameters: the first one the network needs is named.
  const std::string empty = gp_test::tmpPath("sr_no_weights.h5");
  {
    gp::H5Writer w(empty);
    for (const char* k : {"version", "frames", "features", "blocks", "scale", "msfe", "causal", "attention_reduction",
                          "leaky_slope", "position_scale_m", "residual_scale_m", "coarse_side"}) {
      const std::map<std::string, double> v = {{"version", 1}, {"frames", 5}, {"features", 8}, {"blocks", 1},
                                               {"scale", 4}, {"msfe", 1}, {"causal", 0}, {"attention_reduction", 2},
                                               {"leaky_slope", 0.1}, {"position_scale_m", 0.5},
                                               {"residual_scale_m", 0.01}, {"coarse_side", 8}};
      w.setAttribute(k, v.at(k));
    }
    const float x = 1.0f;
    w.writeFloats("unrelated", &x, {1});
    w.commit();
  }
  try {
    gp::SrModel::load(empty);
    FAIL();
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("sfpf.conv0.weight"), std::string::npos) << e.what();
  }
  try {
    gp::SrModel::load(gp_test::tmpPath("missing_sr.h5"));
    FAIL();
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_sr.h5"), std::string::npos);
  }
  // A GCN-like file without the SR attributes.
  const std::string other = gp_test::tmpPath("not_sr.h5");
  {
    gp::H5Writer w(other);
    const float x = 1.0f;
    w.writeFloats("x", &x, {1});
    w.commit();
  }
  try {
    gp::SrModel::load(other);
    FAIL();
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(gp::SrModel::load(path));
}

TEST(SrTrainer, ATinyModelLearnsAKnownDetail) {
  // Coarse images of flat sheets stretched by a random amount per frame, fine targets = their bilinear upsampling
  // plus a detail that depends on the frame (a ripple scaled by the stretch). Untrained, the output is the base
  // (error = the ripple); 120 Adam steps must remove most of it. Catches gradients that do not reach the weights,
  // targets paired with the wrong frame, and a loss on the wrong sign.
  const int n = 8, s = 4, N = n * s, T = 24;
  gp::SrData data;
  data.dir = "synthetic";
  data.scene = "synthetic";
  data.config.coarse_grid = n;
  data.config.fine_grid = N;
  std::mt19937 rng(11);
  std::normal_distribution<float> d(0.0f, 0.05f);
  for (int q = 0; q < 3; ++q) {
    gp::SrSequenceImages seq;
    seq.name = "s" + std::to_string(q);
    seq.validation = q == 2;
    for (int t = 0; t < T; ++t) {
      // The sheet stretched along x by 1 + 5a (a visible in positions relative to the frame's mean).
      std::vector<float> c(3 * n * n, 0.0f);
      const float a = d(rng);
      for (int p = 0; p < n * n; ++p) {
        c[p] = (p % n) * 0.1f * (1.0f + 5.0f * a);
        c[n * n + p] = (p / n) * 0.1f;
      }
      std::vector<float> f;
      gp::SrModelConfig base_only = tinyConfig();
      gp::SrModel zero(base_only, n, 1);
      {
        torch::NoGradGuard no_grad;
        zero.impl().net->to_subpixels->weight.zero_();
        zero.impl().net->to_subpixels->bias.zero_();
      }
      std::vector<const std::vector<float>*> w(5, &c);
      zero.predict(w, f);
      for (int p = 0; p < N * N; ++p) f[2 * N * N + p] += 0.01f * std::sin(0.9f * (p % N)) * (1.0f + 10.0f * a);
      seq.coarse.push_back(c);
      seq.fine.push_back(f);
    }
    data.sequences.push_back(seq);
  }
  gp::SrTrainConfig tc;
  tc.model = tinyConfig();
  tc.epochs = 2;
  tc.iterations_per_epoch = 60;
  tc.batch = 4;
  tc.learning_rate = 3e-3;
  tc.threads = 1;
  tc.validation_stride = 1;
  std::vector<gp::SrEpochReport> reports;
  gp::trainSr(data, tc, [&](const gp::SrEpochReport& r) { reports.push_back(r); });
  ASSERT_EQ(reports.size(), 2u);
  // Untrained error: the ripple's mean magnitude, 0.01 * mean |sin| * ~1 = ~6 mm.
  std::printf("tiny SR: validation %.2f -> %.2f mm\n", reports.front().validation_error_mm, reports.back().validation_error_mm);
  EXPECT_LT(reports.back().validation_error_mm, 3.0);
  EXPECT_LT(reports.back().train_loss, reports.front().train_loss);
}

TEST(SrPredictor, WindowStampsRestartsAndRejections) {
  const int n = 8;
  gp::SrModel model(tinyConfig(), n, 1);
  gp::SrPredictor p(std::move(model), gp::SrPredictorConfig{});
  const gp::TriangleMesh grid = unitGrid(n);
  const MatrixX3fR V = grid.V.cast<float>();
  int64_t t = 10'000'000'000;  // [ns]
  const int64_t dt = 33'333'333, second = 1'000'000'000;
  for (int k = 0; k < 4; ++k) EXPECT_EQ(p.push(V, grid.F, t += dt), gp::SrPredictor::Outcome::kFilling);
  EXPECT_FALSE(p.hasOutput());
  EXPECT_EQ(p.push(V, grid.F, t += dt), gp::SrPredictor::Outcome::kPredicted);
  EXPECT_EQ(p.fineStampNs(), t - 2 * dt);  // the centre of five, exactly
  // The ring wraps: each new frame's output is the centre of the newest five (its first slot reused first).
  for (int k = 0; k < 7; ++k) {
    ASSERT_EQ(p.push(V, grid.F, t += dt), gp::SrPredictor::Outcome::kPredicted);
    EXPECT_EQ(p.fineStampNs(), t - 2 * dt);
  }
  EXPECT_EQ(p.fineVertices().rows(), 32 * 32);
  const MatrixX3fR good = p.fineVertices();
  // NaN: rejected, output kept.
  MatrixX3fR bad = V;
  bad(3, 1) = std::numeric_limits<float>::quiet_NaN();
  std::string why;
  EXPECT_EQ(p.push(bad, grid.F, t += dt, &why), gp::SrPredictor::Outcome::kRejected);
  EXPECT_NE(why.find("non-finite"), std::string::npos);
  EXPECT_EQ((p.fineVertices() - good).norm(), 0.0f);
  // A stamp going backwards and a gap restart the window.
  EXPECT_EQ(p.push(V, grid.F, t - second, &why), gp::SrPredictor::Outcome::kRestarted);
  EXPECT_NE(why.find("backwards"), std::string::npos);
  t -= second;
  EXPECT_EQ(p.push(V, grid.F, t += second, &why), gp::SrPredictor::Outcome::kRestarted);
  EXPECT_NE(why.find("gap"), std::string::npos);
  EXPECT_EQ(p.windowSize(), 1);
  // Another mesh: a 10 x 10 sheet is parameterized and the window restarts.
  const gp::TriangleMesh other = unitGrid(10);
  EXPECT_EQ(p.push(other.V.cast<float>(), other.F, t += dt, &why), gp::SrPredictor::Outcome::kRestarted);
  EXPECT_NE(why.find("changed"), std::string::npos);
  EXPECT_LT(std::abs(p.parameterizationStretch() - 1.0), 0.1);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(p.push(other.V.cast<float>(), other.F, t += dt), gp::SrPredictor::Outcome::kFilling);
  EXPECT_EQ(p.push(other.V.cast<float>(), other.F, t += dt), gp::SrPredictor::Outcome::kPredicted);
  // Faces naming a missing vertex are refused without touching the output.
  gp::MatrixX3iR broken = grid.F;
  broken(0, 0) = 999;
  EXPECT_EQ(p.push(V, broken, t += dt, &why), gp::SrPredictor::Outcome::kRejected);
}

}  // namespace
