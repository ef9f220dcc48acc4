// Hostile files through every loader: empty, truncated, binary garbage, huge counts, the wrong encoding and NaN
// values. Each must be refused with a gp::Error naming the file, without a crash, a hang or a large allocation:
// the bytes every refusal asked the allocator for are counted (malloc_count.h) and must stay under 100 MB. The
// slowest refusal is printed (the README's figure); timing is not asserted here.

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/bench/mlp_baseline.h"
#include "garment_prediction/core/learn/sr/sr_model.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/motion/bvh_clip.h"
#include "garment_prediction/core/motion/joint_map.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"
#include "garment_prediction/core/physics/cloth_material.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "malloc_count.h"
#include "test_util.h"

namespace {

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string writeBytes(const std::string& name, const std::string& bytes) {
  const std::string path = gp_test::tmpPath("hostile_" + name);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

std::string garbage(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng() & 0xff);
  return s;
}

/// UTF-16LE with a byte-order mark: what a Windows editor saves as "Unicode".
std::string utf16(const std::string& text) {
  std::string s = "\xff\xfe";
  for (const char c : text) s += std::string{c, '\0'};
  return s;
}

/// A sparse file of `bytes` (no disk used): larger than any limit.
std::string sparseFile(const std::string& name, size_t bytes) {
  const std::string path = gp_test::tmpPath("hostile_" + name);
  std::ofstream(path, std::ios::trunc) << "x";
  EXPECT_EQ(::truncate(path.c_str(), static_cast<off_t>(bytes)), 0);
  return path;
}

/// An HDF5 file whose datasets claim `dims` but store nothing (unwritten chunks): a few KB.
std::string claimingH5(const std::string& name, const std::vector<std::string>& datasets, std::vector<hsize_t> dims) {
  const std::string path = gp_test::tmpPath("hostile_" + name);
  H5::FileAccPropList access;
  access.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_LATEST);  // the checksummed format the readers require
  H5::H5File file(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList props;
  std::vector<hsize_t> chunk(dims.size(), 1);
  props.setChunk(static_cast<int>(chunk.size()), chunk.data());
  for (const std::string& d : datasets) file.createDataSet(d, H5::PredType::IEEE_F64LE, space, props);
  return path;
}

struct Outcome {
  double slowest_ms = 0.0;
  size_t most_bytes = 0;
  int refused = 0;
};
Outcome g_outcome;

/// `load(path)` must throw a gp::Error that names the file, asking the allocator for less than 100 MB.
void expectRefused(const std::string& what, const std::string& path, const std::function<void(const std::string&)>& load) {
  std::string message;
  bool refused = false;
  const auto t0 = std::chrono::steady_clock::now();
  gp::tools::startCountingAllocations();
  try {
    load(path);
  } catch (const gp::Error& e) {
    refused = true;
    message = e.what();
  } catch (const std::exception& e) {
    message = std::string("not a gp::Error: ") + e.what();
  }
  const size_t bytes = gp::tools::countedAllocationBytes();
  gp::tools::stopCountingAllocations();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(refused) << what << ": " << (message.empty() ? "accepted" : message);
  const std::string file = path.substr(path.find_last_of('/') + 1);
  EXPECT_NE(message.find(file), std::string::npos) << what << ": the message does not name the file: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << what << ": not one line: " << message;
  EXPECT_LT(bytes, 100u << 20) << what << ": asked for " << bytes << " bytes";
  g_outcome.slowest_ms = std::max(g_outcome.slowest_ms, ms);
  g_outcome.most_bytes = std::max(g_outcome.most_bytes, bytes);
  ++g_outcome.refused;
}

/// The generic hostile variants of a valid file: empty, cut in half, garbage (with and without its first bytes).
/// `cut_detectable` is false for formats where the first half of a valid file can be a valid file (YAML scenes,
/// whose keys all have defaults).
void expectGenericRefused(const std::string& kind, const std::string& valid_path, const std::string& ext,
                          const std::function<void(const std::string&)>& load, bool cut_detectable = true) {
  const std::string valid = readBytes(valid_path);
  ASSERT_GT(valid.size(), 64u) << valid_path;
  expectRefused(kind + " empty", writeBytes(kind + "_empty" + ext, ""), load);
  expectRefused(kind + " missing", gp_test::tmpPath("hostile_" + kind + "_missing" + ext), load);
  if (cut_detectable) {
    expectRefused(kind + " truncated", writeBytes(kind + "_truncated" + ext, valid.substr(0, valid.size() / 2)), load);
  }
  expectRefused(kind + " garbage", writeBytes(kind + "_garbage" + ext, garbage(4096, 1)), load);
  expectRefused(kind + " garbage after its header",
                writeBytes(kind + "_garbage_tail" + ext, valid.substr(0, 16) + garbage(valid.size() / 4, 2)), load);
}

TEST(HostileFiles, Meshes) {
  const auto load = [](const std::string& p) { gp::loadMesh(p); };
  gp::TriangleMesh tri;
  tri.V.resize(4, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tri.F.resize(4, 3);
  tri.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const std::string obj = gp_test::tmpPath("valid_tetra.obj"), ply = gp_test::tmpPath("valid_tetra.ply");
  gp::saveObj(tri, obj);
  gp::savePly(tri, {}, ply);
  const std::string off = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  ASSERT_NO_THROW(gp::loadMesh(obj));
  ASSERT_NO_THROW(gp::loadMesh(ply));
  ASSERT_NO_THROW(gp::loadMesh(writeBytes("valid.off", off)));

  expectGenericRefused("obj", gp_test::sourcePath("models/trousers.obj"), ".obj", load);
  expectGenericRefused("ply", ply, ".ply", load);
  expectGenericRefused("off", writeBytes("valid2.off", off + "# padding the file past the 64 bytes of the check\n"), ".off", load);
  // Huge counts: the 1 KB OFF claiming 3.5e11 vertices, a PLY claiming 1e12, counts that fit the limit
  // but not the file, a negative count, and a file past the size limit.
  expectRefused("off huge", writeBytes("huge.off", "OFF\n350000000000 1 0\n" + std::string(1000, ' ')), load);
  expectRefused("off too many for the file", writeBytes("big.off", "OFF\n1000000 1000000 0\n0 0 0\n"), load);
  expectRefused("off negative", writeBytes("negative.off", "OFF\n-4 4 0\n0 0 0\n"), load);
  expectRefused("ply huge", writeBytes("huge.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\n"
                                                   "end_header\n0\n"), load);
  expectRefused("ply binary too many", writeBytes("big.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 100000\n"
                                                              "property float x\nproperty float y\nproperty float z\n"
                                                              "end_header\n" + std::string(1000, '\0')), load);
  // Found by scripts/fuzz: assimp never returned from this one (test/fuzz/crashers/mesh/ply_ascii_unknown_property_type_hang).
  expectRefused("ply ascii property of an unknown type", writeBytes("unknown_type.ply", "ply\nformat ascii 1.0\nelement vertex 4\n"
                                                                       "property float x\nproperty floa 4\nproperty list uchar int "
                                                                       "vertex_indices\nend_header"), load);
  // Found by scripts/fuzz: end_header followed by a vertical tab instead of a line break; assimp never returned
  // (test/fuzz/crashers/mesh/ply_end_header_vertical_tab_hang). The same file with the line break loads.
  const std::string tab_body = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header";
  const std::string tab_data = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expectRefused("ply end_header not alone on its line", writeBytes("end_header_tab.ply", tab_body + "\v" + tab_data), load);
  EXPECT_EQ(gp::loadMesh(writeBytes("end_header_newline.ply", tab_body + "\n" + tab_data)).F.rows(), 1);
  expectRefused("obj past the size limit", sparseFile("huge.obj", size_t(600) << 20), load);
  // Wrong encoding: the OBJ saved as UTF-16; a PLY that says binary but is text.
  expectRefused("obj utf-16", writeBytes("utf16.obj", utf16(readBytes(obj))), load);
  std::string wrong_format = readBytes(ply);
  wrong_format.replace(wrong_format.find("ascii"), 5, "binary_big_endian");
  expectRefused("ply says binary", writeBytes("wrong_format.ply", wrong_format), load);
  // NaN and out-of-range values.
  expectRefused("obj nan", writeBytes("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), load);
  expectRefused("off nan", writeBytes("nan.off", "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), load);
  expectRefused("obj index out of range", writeBytes("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n"), load);
  expectRefused("off index out of range", writeBytes("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2000000000\n"), load);
  expectRefused("obj degenerate only", writeBytes("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), load);
}

TEST(HostileFiles, Bvh) {
  const auto load = [](const std::string& p) { gp::loadBvh(p); };
  const std::string cmu = "/usr/share/assimp/models/BVH/01_01.bvh";
  expectGenericRefused("bvh", cmu, ".bvh", load);
  const std::string head = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation "
                           "Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\n";
  ASSERT_NO_THROW(gp::loadBvh(writeBytes("valid.bvh", head + "Frames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n1 0 0 0 0 10\n")));
  expectRefused("bvh huge frames", writeBytes("huge_frames.bvh", head + "Frames: 1000000000000\nFrame Time: 0.01\n0 0 0 0 0 0\n"), load);
  expectRefused("bvh frames beyond the file", writeBytes("many_frames.bvh", head + "Frames: 100000\nFrame Time: 0.01\n0 0 0 0 0 0\n"), load);
  expectRefused("bvh channels", writeBytes("channels.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 100000000\n}\nMOTION\n"
                                                          "Frames: 1\nFrame Time: 0.01\n0\n"), load);
  std::string deep = "HIERARCHY\nROOT J\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 0; i < 100000; ++i) deep += "JOINT J\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  expectRefused("bvh nested 100000 deep", writeBytes("deep.bvh", deep), load);
  expectRefused("bvh frame time", writeBytes("frame_time.bvh", head + "Frames: 1\nFrame Time: nan\n0 0 0 0 0 0\n"), load);
  expectRefused("bvh nan rotation", writeBytes("nan.bvh", head + "Frames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\n0 0 0 nan 0 0\n"), load);
  expectRefused("bvh nan position", writeBytes("nan_position.bvh", head + "Frames: 2\nFrame Time: 0.01\n0 0 0 0 0 0\nnan 0 0 0 0 0\n"), load);
  expectRefused("bvh utf-16", writeBytes("utf16.bvh", utf16(head + "Frames: 1\nFrame Time: 0.01\n0 0 0 0 0 0\n")), load);
  expectRefused("bvh past the size limit", sparseFile("huge.bvh", size_t(600) << 20), load);
}

TEST(HostileFiles, Hdf5Files) {
  // Body models, sequences, multi-precision sequences, GCN and SR models all read through H5Reader.
  const auto body = [](const std::string& p) { gp::loadBodyModel(p); };
  const auto sequence = [](const std::string& p) { gp::loadSequence(p); };
  const auto multiprecision = [](const std::string& p) { gp::loadMultiPrecision(p); };
  const auto gcn = [](const std::string& p) { gp::loadGcnModel(p); };
  const auto sr = [](const std::string& p) { gp::SrModel::load(p); };
  expectGenericRefused("body", gp_test::sourcePath("models/mannequin.h5"), ".h5", body);
  expectGenericRefused("gcn", gp_test::sourcePath("models/trousers_gcn.h5"), ".h5", gcn);
  expectGenericRefused("sr", gp_test::sourcePath("models/flag_sr.h5"), ".h5", sr);
  // A short real sequence to cut and corrupt.
  gp::ClothSequence seq;
  seq.scene = "hostile";
  seq.rest = gp_test::garment("trousers");
  for (int f = 0; f < 3; ++f) seq.frames.push_back(seq.rest.V.cast<float>());
  const std::string seq_path = gp_test::tmpPath("valid_sequence.h5");
  gp::saveSequence(seq, seq_path);
  ASSERT_NO_THROW(gp::loadSequence(seq_path));
  expectGenericRefused("sequence", seq_path, ".h5", sequence);
  expectGenericRefused("multiprecision", seq_path, ".h5", multiprecision);
  // Huge counts in a few kilobytes: datasets claiming 1e9 x 3 elements (unwritten chunks read as zeros).
  expectRefused("body huge", claimingH5("huge_body.h5", {"v_template", "f"}, {1000000000, 3}), body);
  expectRefused("sequence huge", claimingH5("huge_sequence.h5", {"faces", "positions", "poses"}, {1000000, 10000, 3}), sequence);
  expectRefused("gcn huge", claimingH5("huge_gcn.h5", {"garment_vertices"}, {1000000000, 3}), gcn);
  expectRefused("dataset huge", claimingH5("huge_generic.h5", {"x"}, {100000, 100000}),
                [](const std::string& p) { gp::H5Reader(p).read("x"); });
  // Fits the element bound but not the bytes stored: 1e8 doubles in an uncompressed, unwritten dataset.
  expectRefused("dataset unwritten", claimingH5("unwritten.h5", {"x"}, {100000000}),
                [](const std::string& p) { gp::H5Reader(p).read("x"); });
  // NaN-valued: the mannequin with NaN in its template.
  {
    const std::string nan_body = gp_test::tmpPath("hostile_nan_body.h5");
    gp::H5Reader in(gp_test::sourcePath("models/mannequin.h5"));
    gp::H5Writer out(nan_body);
    for (const char* name : {"v_template", "f", "J_regressor", "weights", "posedirs", "shapedirs", "kintree_table"}) {
      gp::H5Array a = in.read(name);
      if (std::string(name) == "v_template") a.values[7] = std::nan("");
      out.writeDoubles(name, a.values.data(), a.dims);
    }
    out.commit();
    expectRefused("body nan", nan_body, body);
  }
  }

TEST(HostileFiles, YamlFiles) {
  const auto map = [](const std::string& p) { gp::loadJointMap(p); };
  const auto scene = [](const std::string& p) { gp::loadScene(p, gp_test::sourcePath("")); };
  const auto material = [](const std::string& p) { gp::loadMaterial(p, "cotton"); };
  const auto plan = [](const std::string& p) { gp::loadPlan(p); };
  const std::string cmu = gp_test::sourcePath("config/joint_maps/cmu.yaml");
  expectGenericRefused("joint_map", cmu, ".yaml", map);
  expectGenericRefused("scene", gp_test::sourcePath("config/scenes/flag.yaml"), ".yaml", scene, false);
  expectGenericRefused("materials", gp_test::sourcePath("config/materials.yaml"), ".yaml", material);
  expectRefused("plan empty", writeBytes("plan_empty.yaml", ""), plan);
  expectRefused("plan garbage", writeBytes("plan_garbage.yaml", garbage(2048, 3)), plan);
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  expectRefused("joint map nested", writeBytes("nested_map.yaml", "joints: " + deep + "\n"), map);
  expectRefused("scene nested", writeBytes("nested_scene.yaml", "kind: " + deep + "\n"), scene);
  expectRefused("plan nested", writeBytes("nested_plan.yaml", deep + "\n"), plan);
  expectRefused("joint map utf-16", writeBytes("utf16_map.yaml", utf16(readBytes(cmu))), map);
  expectRefused("joint map latin-1", writeBytes("latin1_map.yaml", "joints:\n  pelvis: H\xe9\n"), map);
  expectRefused("joint map past the size limit", sparseFile("huge_map.yaml", size_t(2) << 20), map);
  expectRefused("joint map nan correction",
                writeBytes("nan_map.yaml", "joints:\n  pelvis: H\n  left_hip: L\n  right_hip: R\nrest_correction_deg:\n"
                                           "  pelvis: [.nan, 0, 0]\n"), map);
  expectRefused("joint map nan scale", writeBytes("nan_scale.yaml", "scale_m_per_unit: .nan\njoints:\n  pelvis: H\n"
                                                                    "  left_hip: L\n  right_hip: R\n"), map);
  std::string flag = readBytes(gp_test::sourcePath("config/scenes/flag.yaml"));
  expectRefused("scene nan fps", writeBytes("nan_scene.yaml", flag + "\nfps: .nan\n"), scene);
  std::string materials = readBytes(gp_test::sourcePath("config/materials.yaml"));
  const size_t at = materials.find("thickness_m:", materials.find("cotton:"));
  ASSERT_NE(at, std::string::npos);
  materials.replace(at, materials.find('\n', at) - at, "thickness_m: .nan");
  expectRefused("materials nan", writeBytes("nan_materials.yaml", materials), material);
}

TEST(HostileFiles, ModelArchives) {
  // The MLP baseline is a LibTorch archive whose sizes decide what is allocated before its weights are read.
  const auto mlp = [](const std::string& p) { gp::MlpBaseline::load(p); };
  expectRefused("mlp empty", writeBytes("mlp_empty.pt", ""), mlp);
  expectRefused("mlp garbage", writeBytes("mlp_garbage.pt", garbage(8192, 4)), mlp);
  expectRefused("mlp zip garbage", writeBytes("mlp_zip.pt", "PK\x03\x04" + garbage(8192, 5)), mlp);
}

/// The figures of the refusals above, printed once after all tests (the README's line); nothing to assert here.
class HostileFilesSummary : public testing::Environment {
 public:
  void TearDown() override {
    if (g_outcome.refused == 0) return;  // filtered out
    std::printf("%d hostile files refused; slowest %.1f ms; most bytes requested by one refusal %.1f MB\n",
                g_outcome.refused, g_outcome.slowest_ms, g_outcome.most_bytes / 1048576.0);
  }
};
[[maybe_unused]] testing::Environment* const g_summary = testing::AddGlobalTestEnvironment(new HostileFilesSummary);

}  // namespace
