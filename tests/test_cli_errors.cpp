// Bad input of every kind through the real command line: a message that names the problem and
// the fix, a non-zero exit, and no output file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/wait.h>

namespace {
namespace fs = std::filesystem;

struct RunResult {
  int exit_code;
  std::string err;
};

class CliErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shellsound_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    // A good small mesh: an octahedron (closed), in metres.
    write("good.obj", "v 0.1 0 0\nv -0.1 0 0\nv 0 0.1 0\nv 0 -0.1 0\nv 0 0 0.1\nv 0 0 -0.1\n"
                      "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
  RunResult run(const std::string& args) const {
    const std::string err = path("stderr.txt");
    const int status = std::system((std::string(SHELLSOUND_BINARY) + " " + args + " >/dev/null 2>" + err).c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WEXITSTATUS(status), ss.str()};
  }
  // Runs `modes` on `mesh` with extra args; expects failure mentioning `words` and no output.
  void expect_refused(const std::string& mesh, const std::string& extra, std::initializer_list<const char*> words) {
    const std::string out = path("out.modes.h5");
    const RunResult r = run("modes " + path(mesh) + " -o " + out + " --modes 3 " + extra);
    EXPECT_NE(r.exit_code, 0) << r.err;
    for (const char* w : words) EXPECT_NE(r.err.find(w), std::string::npos) << "missing '" << w << "' in: " << r.err;
    EXPECT_NE(r.err.find("fix:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& entry : fs::directory_iterator(dir_))  // no temporary left behind either
      EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
  fs::path dir_;
};

TEST_F(CliErrors, NonManifoldMesh) {
  write("nm.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 -0.1 0\nv 0 0 0.1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  expect_refused("nm.obj", "", {"non-manifold"});
}
TEST_F(CliErrors, OpenMeshWhereClosedIsNeeded) {
  write("open.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0.1 0.1 0\nf 1 2 3\nf 2 4 3\n");
  expect_refused("open.obj", "--require-closed", {"open", "boundary"});
}
TEST_F(CliErrors, ZeroAreaTriangle) {
  write("deg.obj", "v 0 0 0\nv 0.1 0 0\nv 0.2 0 0\nv 0 0.1 0\nf 1 2 3\nf 1 2 4\n");
  expect_refused("deg.obj", "", {"degenerate"});
}
TEST_F(CliErrors, NaNCoordinate) {
  write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 0.1 0\nf 1 2 3\n");
  expect_refused("nan.obj", "", {"finite"});
}
TEST_F(CliErrors, MillimetreMeshWithoutUnits) {
  write("mm.obj", "v 100 0 0\nv -100 0 0\nv 0 100 0\nv 0 -100 0\nv 0 0 100\nv 0 0 -100\n"
                  "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n");
  expect_refused("mm.obj", "", {"--units"});
  // ...and with the unit said, it runs.
  const RunResult ok = run("modes " + path("mm.obj") + " --units mm --modes 2 -o " + path("mm.modes.h5"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(path("mm.modes.h5")));
}
TEST_F(CliErrors, NegativeThickness) { expect_refused("good.obj", "--thickness -1e-3", {"thickness"}); }
TEST_F(CliErrors, IncompressiblePoissonRatio) {
  write("bad_nu.json", R"({"youngs_modulus": 2e11, "poisson_ratio": 0.5, "density": 7850})");
  expect_refused("good.obj", "--material " + path("bad_nu.json"), {"poisson_ratio"});
}
TEST_F(CliErrors, NonPositiveYoungsModulus) {
  write("bad_e.json", R"({"youngs_modulus": 0, "poisson_ratio": 0.3, "density": 7850})");
  expect_refused("good.obj", "--material " + path("bad_e.json"), {"youngs_modulus"});
}
TEST_F(CliErrors, UnknownMaterial) { expect_refused("good.obj", "--material unobtainium", {"unknown material"}); }
TEST_F(CliErrors, BrokenJson) {
  write("broken.json", R"({"youngs_modulus": 2e11, "poisson_ratio": )");
  expect_refused("good.obj", "--material " + path("broken.json"), {"JSON"});
}
TEST_F(CliErrors, UnknownJsonKey) {
  write("typo.json", R"({"youngs_modulus": 2e11, "poisson": 0.3, "density": 7850})");
  expect_refused("good.obj", "--material " + path("typo.json"), {"unknown key", "poisson"});
}
TEST_F(CliErrors, ZeroModes) {
  const std::string out = path("zero.modes.h5");
  const RunResult r = run("modes " + path("good.obj") + " --modes 0 -o " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--modes"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}
TEST_F(CliErrors, UnwritableOutput) {
  const RunResult r = run("modes " + path("good.obj") + " --modes 2 -o " + path("no/such/dir/out.modes.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("no")));
}
// A device or pipe given as -o is refused, not renamed over (as root, `-o /dev/null` would
// otherwise leave a regular file where the device was).
TEST_F(CliErrors, OutputThatIsNotARegularFile) {
  const std::string fifo = path("pipe.modes.h5");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = run("modes " + path("good.obj") + " --modes 2 -o " + fifo);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
}
TEST_F(CliErrors, MissingMeshFile) { expect_refused("nothing_here.obj", "", {"nothing_here.obj"}); }
TEST_F(CliErrors, InfoOnCorruptFile) {
  write("corrupt.modes.h5", "this is not HDF5");
  const RunResult r = run("info " + path("corrupt.modes.h5"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("HDF5"), std::string::npos) << r.err;
}
TEST_F(CliErrors, GoodRunWritesAFileThatInfoAccepts) {
  const RunResult r = run("modes " + path("good.obj") + " --modes 2 -o " + path("ok.modes.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RunResult info = run("info " + path("ok.modes.h5"));
  EXPECT_EQ(info.exit_code, 0) << info.err;
}

}  // namespace
