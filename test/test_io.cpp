// Files: body model HDF5 (load, save, rejection of malformed files), mesh import, the SMPL converter.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "test_util.h"

namespace {

/// Expects `fn` to throw FileError whose message contains every one of `parts`.
template <typename Fn>
void expectFileError(Fn fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "no error";
  } catch (const gp::FileError& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

/// Writes the mannequin with one array replaced, to test the loader's checks.
std::string writeVariant(const std::string& name, const std::string& array, const std::vector<double>& values,
                         const std::vector<size_t>& dims) {
  const std::string path = gp_test::tmpPath(name);
  const gp::H5Reader in(gp_test::sourcePath("models/mannequin.h5"));
  gp::H5Writer out(path);
  for (const char* a : {"v_template", "f", "J_regressor", "weights", "posedirs", "shapedirs", "kintree_table"}) {
    if (array == a) {
      if (!values.empty()) out.writeDoubles(a, values.data(), dims);
      continue;
    }
    const gp::H5Array x = in.read(a);
    out.writeDoubles(a, x.values.data(), x.dims);
  }
  out.commit();
  return path;
}

TEST(BodyModelFile, RoundTrip) {
  const gp::BodyModel& m = *gp_test::mannequin();
  const std::string path = gp_test::tmpPath("roundtrip.h5");
  gp::saveBodyModel(m, path);
  const gp::BodyModel r = gp::loadBodyModel(path);
  EXPECT_EQ(r.v_template, m.v_template);
  EXPECT_EQ(r.faces, m.faces);
  EXPECT_EQ(r.j_regressor, m.j_regressor);
  EXPECT_EQ(r.weights, m.weights);
  EXPECT_EQ(r.shapedirs, m.shapedirs);
  EXPECT_EQ(r.parents, m.parents);
  ASSERT_EQ(r.primitives.size(), m.primitives.size());
  EXPECT_EQ(r.primitives[3].shape_dirs, m.primitives[3].shape_dirs);
}

TEST(BodyModelFile, MalformedFilesAreRejectedByName) {
  expectFileError([] { gp::loadBodyModel(gp_test::tmpPath("missing.h5")); }, {"missing.h5"});
  const std::string text = gp_test::tmpPath("text.h5");
  std::ofstream(text) << "not hdf5";
  expectFileError([&] { gp::loadBodyModel(text); }, {"text.h5", "not an HDF5 file"});

  const int V = gp_test::mannequin()->numVertices();
  const std::string no_weights = writeVariant("no_weights.h5", "weights", {}, {});
  expectFileError([&] { gp::loadBodyModel(no_weights); }, {"no_weights.h5", "'weights' is missing"});

  const std::string short_weights =
      writeVariant("short_weights.h5", "weights", std::vector<double>(V * 23, 1.0 / 23), {size_t(V), 23});
  expectFileError([&] { gp::loadBodyModel(short_weights); }, {"'weights'", "expected", "24"});

  std::vector<double> w(V * 24, 0.0);
  for (int i = 0; i < V; ++i) w[i * 24] = 0.5;  // rows sum to 0.5
  const std::string unnormalized = writeVariant("unnormalized.h5", "weights", w, {size_t(V), 24});
  expectFileError([&] { gp::loadBodyModel(unnormalized); }, {"weights of vertex 0 sum to"});

  const gp::H5Array f = gp::H5Reader(gp_test::sourcePath("models/mannequin.h5")).read("f");
  std::vector<double> bad_f = f.values;
  bad_f[5] = V + 10;
  const std::string bad_faces = writeVariant("bad_faces.h5", "f", bad_f, f.dims);
  expectFileError([&] { gp::loadBodyModel(bad_faces); }, {"'f'", "outside"});

  std::vector<double> kt(48, 0.0);
  for (int j = 0; j < 24; ++j) kt[j] = j + 1;  // every parent after its child
  const std::string bad_tree = writeVariant("bad_tree.h5", "kintree_table", kt, {2, 24});
  expectFileError([&] { gp::loadBodyModel(bad_tree); }, {"kintree_table"});
}

/// Files in the scratch directory whose names begin with `prefix` (the temporary names are <path>.tmp-<pid>).
std::vector<std::string> filesStartingWith(const std::string& prefix) {
  const std::filesystem::path p(prefix);
  std::vector<std::string> found;
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path())) {
    if (e.path().filename().string().rfind(p.filename().string(), 0) == 0) found.push_back(e.path().string());
  }
  return found;
}

TEST(BodyModelFile, NothingIsLeftBehindWhenAWriteIsAbandoned) {
  const std::string path = gp_test::tmpPath("abandoned.h5");
  for (const std::string& stale : filesStartingWith(path)) std::remove(stale.c_str());
  {
    gp::H5Writer out(path);
    const double x = 1.0;
    out.writeDoubles("x", &x, {1});
    EXPECT_EQ(filesStartingWith(path).size(), 1u) << "the writer does not write to a temporary file";
    EXPECT_FALSE(std::ifstream(path).good()) << "the final name exists before the commit";
  }  // no commit
  EXPECT_TRUE(filesStartingWith(path).empty()) << "the final file or its temporary file was left behind";
}

TEST(AtomicFile, AFailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const std::string path = gp_test::tmpPath("atomic.txt");
  for (const std::string& stale : filesStartingWith(path)) std::remove(stale.c_str());
  gp::writeFileAtomically(path, [](std::ostream& out) { out << "old\n"; });
  EXPECT_THROW(gp::writeFileAtomically(path, [](std::ostream& out) {
                 out << "half a file";
                 throw gp::InputError("the writer failed");
               }),
               gp::InputError);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");
  EXPECT_EQ(filesStartingWith(path).size(), 1u) << "a temporary file was left behind";
}

TEST(AtomicFile, CsvRowsAreAppendedWholeUnderTheirHeader) {
  const std::string path = gp_test::tmpPath("table.csv");
  for (const std::string& stale : filesStartingWith(path)) std::remove(stale.c_str());
  gp::appendCsvRow(path, "a,b", "1,2");
  gp::appendCsvRow(path, "a,b", "3,4");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "a,b\n1,2\n3,4\n");
  // Another table's file is refused by name and left as it was.
  try {
    gp::appendCsvRow(path, "x,y,z", "5,6,7");
    FAIL() << "appended under another header";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("table.csv"), std::string::npos) << e.what();
  }
  std::ifstream again(path);
  std::stringstream after;
  after << again.rdbuf();
  EXPECT_EQ(after.str(), text.str());
  EXPECT_EQ(filesStartingWith(path).size(), 1u);
}

TEST(MeshFile, ObjRoundTripAndRejection) {
  const gp::TriangleMesh& g = gp_test::garment("trousers");
  const std::string path = gp_test::tmpPath("trousers.obj");
  gp::saveObj(g, path);
  const gp::TriangleMesh r = gp::loadMesh(path);
  ASSERT_EQ(r.V.rows(), g.V.rows());
  EXPECT_EQ(r.F, g.F);
  EXPECT_LT((r.V - g.V).cwiseAbs().maxCoeff(), 1e-8);

  const std::string bad_index = gp_test::tmpPath("bad_index.obj");
  std::ofstream(bad_index) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  expectFileError([&] { gp::loadMesh(bad_index); }, {"bad_index.obj"});
  const std::string degenerate = gp_test::tmpPath("degenerate.obj");
  std::ofstream(degenerate) << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
  expectFileError([&] { gp::loadMesh(degenerate); }, {"degenerate.obj", "degenerate"});
  const std::string garbage = gp_test::tmpPath("garbage.obj");
  std::ofstream(garbage) << "\x01\x02 nothing here\n";
  expectFileError([&] { gp::loadMesh(garbage); }, {"garbage.obj"});
}

TEST(SmplConverter, ConvertsAPickleWithSmplsLayout) {
  const std::string pkl = gp_test::tmpPath("smpl_like.pkl"), expected = gp_test::tmpPath("smpl_expected.h5"),
                    out = gp_test::tmpPath("smpl_converted.h5");
  const std::string py = "/usr/bin/python3 ";
  ASSERT_EQ(std::system((py + gp_test::sourcePath("test/make_smpl_pickle.py") + " " + pkl + " " + expected).c_str()), 0);
  ASSERT_EQ(std::system((py + gp_test::sourcePath("scripts/convert_smpl_model.py") + " " + pkl + " " + out).c_str()), 0);
  const gp::BodyModel m = gp::loadBodyModel(out);
  const gp::H5Reader ref(expected);
  auto same = [](const double* a, const std::vector<double>& b) {
    double d = 0;
    for (size_t i = 0; i < b.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
    return d;
  };
  EXPECT_EQ(same(m.v_template.data(), ref.read("v_template").values), 0.0);
  const Eigen::Matrix<double, -1, -1, Eigen::RowMajor> jr = m.j_regressor, w = m.weights, pd = m.posedirs, sd = m.shapedirs;
  EXPECT_EQ(same(jr.data(), ref.read("J_regressor").values), 0.0);
  EXPECT_EQ(same(w.data(), ref.read("weights").values), 0.0);
  EXPECT_EQ(same(pd.data(), ref.read("posedirs").values), 0.0);
  EXPECT_EQ(same(sd.data(), ref.read("shapedirs").values), 0.0);
  EXPECT_EQ(m.parents, gp::kSmplParents);
  EXPECT_TRUE(m.hasPoseBlendShapes());
  EXPECT_TRUE(m.primitives.empty());

  // A pickle without the SMPL arrays: the converter exits non-zero and writes nothing.
  const std::string bad = gp_test::tmpPath("not_smpl.pkl"), bad_out = gp_test::tmpPath("not_smpl.h5");
  std::remove(bad_out.c_str());
  ASSERT_EQ(std::system((py + "-c \"import pickle; pickle.dump({'f': 1}, open('" + bad + "', 'wb'))\"").c_str()), 0);
  EXPECT_NE(std::system((py + gp_test::sourcePath("scripts/convert_smpl_model.py") + " " + bad + " " + bad_out + " 2>/dev/null").c_str()), 0);
  EXPECT_FALSE(std::ifstream(bad_out).good());
}

}  // namespace
