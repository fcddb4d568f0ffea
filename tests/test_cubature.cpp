// Optimized cubature (synthesis/nonlinear/cubature.h, docs/theory.md §6): training on a small can reaches the
// tolerance with held-out error ≤ 1.5× the training error; the greedy history never gets worse;
// the file round-trips; files of another model, corrupt files, out-of-range elements and negative
// weights are refused with a message naming the field; the CLI exits 2 and writes nothing on bad
// input.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "acoustics/source_hash.h"
#include "common/error.h"
#include "meshes/generators.h"
#include "modal/shell_modes.h"
#include "synthesis/nonlinear/cubature.h"
#include "tests/small_can_modes.h"

namespace shellsound {
namespace {

namespace fs = std::filesystem;

// A can of about 1200 triangles, 12 modes (the bending–stretching coupling of a curved shell).
const ModalModel& small_can() {
  static const ModalModel model = testing_helpers::small_can_modes(1200, 12);
  return model;
}

struct Trained {
  ReducedBasis basis;
  CubatureRule rule;
  CubatureReport report;
};

const Trained& trained() {
  static const Trained t = [] {
    Trained t;
    t.basis = modal_basis(small_can(), 0);
    CubatureOptions o;
    o.tolerance = 0.05;
    o.max_points = 600;
    o.progress = false;
    t.rule = train_cubature(small_can(), t.basis, o, &t.report);
    return t;
  }();
  return t;
}

class CubatureFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shellsound_test_cubature_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Expects read_cubature(file, model) to throw InputError whose message contains `word`.
  static void expect_refused(const std::string& file, const ModalModel& model, const std::string& word) {
    try {
      read_cubature(file, model);
      ADD_FAILURE() << file << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.problem()).find(file), std::string::npos) << "the message does not name the file";
      EXPECT_FALSE(e.fix().empty());
    }
  }
  fs::path dir_;
};

TEST(Cubature, TrainingReachesToleranceAndGeneralizesToHeldOutPoses) {
  const Trained& t = trained();
  const CubatureRule& rule = t.rule;
  std::printf("small can: %d triangles, r = %d: %d points, training %.4f, held-out %.4f (x1), %.4f (x2), %.2f s\n",
              small_can().mesh.num_triangles(), rule.num_modes, rule.num_points(), rule.training_error,
              rule.holdout_error, rule.holdout_error_2x, rule.training_seconds);
  EXPECT_EQ(t.report.stop_reason, "tolerance");
  EXPECT_LE(rule.training_error, 0.05);
  EXPECT_GT(rule.num_points(), 0);
  EXPECT_LT(rule.num_points(), small_can().mesh.num_triangles() / 2);
  // The criterion: held-out error at the training magnitude ≤ 1.5 × the training error.
  EXPECT_LE(rule.holdout_error, 1.5 * rule.training_error);
  EXPECT_GT(rule.holdout_error, 0.0);
  EXPECT_TRUE(std::isfinite(rule.holdout_error_2x));
  EXPECT_LT(rule.holdout_error_2x, 1.0);
  for (double w : rule.weights) EXPECT_GT(w, 0.0);
  // Adding a column to an NNLS problem cannot raise its optimum: the history never gets worse.
  ASSERT_FALSE(rule.history_error.empty());
  for (size_t k = 1; k < rule.history_error.size(); ++k)
    EXPECT_LE(rule.history_error[k], rule.history_error[k - 1] * (1 + 1e-9)) << "step " << k;
  // The poses span the requested peak deflection, 0.1 h .. 3 h.
  const double h = small_can().material.thickness;
  EXPECT_DOUBLE_EQ(rule.deflection_min, 0.1 * h);
  EXPECT_DOUBLE_EQ(rule.deflection_max, 3.0 * h);
  // The stored held-out error is what an independent evaluation on the same poses gives.
  const auto exact = make_exact_remainder(small_can(), t.basis);
  const auto cubature = make_cubature_remainder(small_can(), t.basis, rule);
  const Eigen::MatrixXd H = sample_training_poses(small_can(), t.basis, rule.holdout_poses, rule.deflection_min,
                                                  rule.deflection_max, rule.seed + 1000003ULL);
  EXPECT_NEAR(cubature_error(*exact, *cubature, H), rule.holdout_error, 1e-12);
  // A rule with only the first tenth of the points is clearly worse (the error metric sees it).
  CubatureRule few = rule;
  few.elements.resize(std::max<size_t>(1, rule.elements.size() / 10));
  few.weights.resize(few.elements.size());
  EXPECT_GT(cubature_error(*exact, *make_cubature_remainder(small_can(), t.basis, few), H), 2 * rule.holdout_error);
}

TEST(Cubature, PosesHaveTheRequestedPeakDeflection) {
  const ModalModel& m = small_can();
  const ReducedBasis basis = modal_basis(m, 0);
  const Eigen::MatrixXd Q = sample_training_poses(m, basis, 20, 1e-5, 1e-3, 4);
  const Eigen::MatrixXd disp = basis.U.topRows(3 * m.mesh.num_vertices()) * Q;
  double lo = 1, hi = 0;
  for (int t = 0; t < Q.cols(); ++t) {
    double peak = 0;
    for (int v = 0; v < m.mesh.num_vertices(); ++v) peak = std::max(peak, disp.col(t).segment<3>(3 * v).norm());
    lo = std::min(lo, peak), hi = std::max(hi, peak);
  }
  EXPECT_GE(lo, 1e-5 * (1 - 1e-12));
  EXPECT_LE(hi, 1e-3 * (1 + 1e-12));
  EXPECT_LE(lo, 2e-5);  // stratified log-uniform: the ends of the range are reached
  EXPECT_GE(hi, 0.5e-3);
}

TEST_F(CubatureFiles, RoundTrip) {
  const Trained& t = trained();
  const std::string file = path("can.cubature.h5");
  write_cubature(t.rule, file);
  const CubatureRule r = read_cubature(file, small_can());
  EXPECT_EQ(r.elements, t.rule.elements);
  EXPECT_EQ(r.weights, t.rule.weights);
  EXPECT_EQ(r.mode_index, t.rule.mode_index);
  EXPECT_EQ(r.num_modes, t.rule.num_modes);
  EXPECT_EQ(r.training_error, t.rule.training_error);
  EXPECT_EQ(r.holdout_error, t.rule.holdout_error);
  EXPECT_EQ(r.holdout_error_2x, t.rule.holdout_error_2x);
  EXPECT_EQ(r.deflection_min, t.rule.deflection_min);
  EXPECT_EQ(r.deflection_max, t.rule.deflection_max);
  EXPECT_EQ(r.poses, t.rule.poses);
  EXPECT_EQ(r.seed, t.rule.seed);
  EXPECT_EQ(r.history_points, t.rule.history_points);
  EXPECT_EQ(r.history_error, t.rule.history_error);
  EXPECT_EQ(r.source_modes_sha256, source_modes_sha256(small_can()));
  // The same forces from the file's rule.
  const Eigen::VectorXd q = sample_training_poses(small_can(), t.basis, 1, 1e-4, 1e-4, 11).col(0);
  Eigen::VectorXd f0, f1;
  make_cubature_remainder(small_can(), t.basis, t.rule)->evaluate(q, &f0);
  make_cubature_remainder(small_can(), t.basis, r)->evaluate(q, &f1);
  EXPECT_EQ(f0, f1);
  // No temporary file is left beside it.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) ++files, (void)entry;
  EXPECT_EQ(files, 1);
}

TEST_F(CubatureFiles, RefusesAnotherModelsFile) {
  const std::string file = path("can.cubature.h5");
  write_cubature(trained().rule, file);
  ModalModel other = small_can();
  other.material.thickness *= 1.01;  // another model: its hash differs
  expect_refused(file, other, "another modal model");
}

TEST_F(CubatureFiles, RefusesCorruptAndForeignFiles) {
  const std::string file = path("can.cubature.h5");
  write_cubature(trained().rule, file);
  // Truncated to half its size.
  const auto size = fs::file_size(file);
  fs::resize_file(file, size / 2);
  EXPECT_THROW(read_cubature(file, small_can()), InputError);
  // Not HDF5 at all.
  { std::ofstream(path("junk.cubature.h5")) << "not an hdf5 file\n"; }
  EXPECT_THROW(read_cubature(path("junk.cubature.h5"), small_can()), InputError);
  // Missing.
  EXPECT_THROW(read_cubature(path("missing.cubature.h5"), small_can()), InputError);
  // A modal model is not a cubature file.
  write_modal_model(small_can(), path("can.modes.h5"));
  expect_refused(path("can.modes.h5"), small_can(), "schema");
}

TEST_F(CubatureFiles, RefusesElementsOutOfRangeAndNegativeWeights) {
  CubatureRule rule = trained().rule;
  rule.elements[0] = small_can().mesh.num_triangles() + 5;
  write_cubature(rule, path("range.cubature.h5"));
  expect_refused(path("range.cubature.h5"), small_can(), "out of range");
  // A negative weight written behind shellsound's back (write_cubature refuses to write one).
  const std::string file = path("negative.cubature.h5");
  write_cubature(trained().rule, file);
  {
    std::vector<double> w = trained().rule.weights;
    w[1] = -0.5;
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t d = H5Dopen2(f, "/elements/weight", H5P_DEFAULT);
    ASSERT_GE(d, 0);
    ASSERT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, w.data()), 0);
    H5Dclose(d);
    H5Fclose(f);
  }
  expect_refused(file, small_can(), "/elements/weight");
  EXPECT_THROW(write_cubature([] {
                 CubatureRule r = trained().rule;
                 r.weights[0] = -1;
                 return r;
               }(), path("never.cubature.h5")),
               std::logic_error);
  EXPECT_FALSE(fs::exists(path("never.cubature.h5")));
}

TEST_F(CubatureFiles, CommandLineTrainsAndRefusesBadInput) {
  write_modal_model(small_can(), path("can.modes.h5"));
  auto run = [&](const std::string& args) {
    const std::string err = path("stderr.txt");
    const int status = std::system((std::string(SHELLSOUND_BINARY) + " --log-level warn cubature " + args +
                                    " >/dev/null 2>" + err).c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    return std::make_pair(WEXITSTATUS(status), ss.str());
  };
  // Missing model: exit 2, a message naming it, no output.
  auto r = run(path("missing.modes.h5") + " -o " + path("a.cubature.h5"));
  EXPECT_EQ(r.first, 2) << r.second;
  EXPECT_NE(r.second.find("missing.modes.h5"), std::string::npos) << r.second;
  EXPECT_FALSE(fs::exists(path("a.cubature.h5")));
  // More modes than the model has.
  r = run(path("can.modes.h5") + " -o " + path("b.cubature.h5") + " --modes 99");
  EXPECT_EQ(r.first, 2) << r.second;
  EXPECT_FALSE(fs::exists(path("b.cubature.h5")));
  // A bad tolerance.
  r = run(path("can.modes.h5") + " -o " + path("c.cubature.h5") + " --tolerance 0");
  EXPECT_EQ(r.first, 2) << r.second;
  EXPECT_FALSE(fs::exists(path("c.cubature.h5")));
  // A small training run writes a file that belongs to the model.
  r = run(path("can.modes.h5") + " -o " + path("d.cubature.h5") + " --modes 6 --max-points 40 --poses 30");
  ASSERT_EQ(r.first, 0) << r.second;
  const CubatureRule rule = read_cubature(path("d.cubature.h5"), small_can());
  EXPECT_EQ(rule.num_modes, 6);
  EXPECT_LE(rule.num_points(), 40);
}

}  // namespace
}  // namespace shellsound
