// A modal model written by another program (issue 3, "must hold"): tests/data/
// write_pulsating_sphere_modes.py writes, with numpy + h5py only, a `*.modes.h5`
// (docs/file-formats.md#modesh5-a-modal-model) for a 5120-triangle thin sphere whose one mode is
// its breathing mode (φ = U n̂, mass-normalized, λ = 2E/(ρa²(1−ν)), ka = 0.99). Through the real
// command line, `shellsound info` accepts it and `shellsound transfer --preset draft` maps it; the
// map must match the exact pulsating sphere (acoustics/analytic_radiators.h) within the draft
// preset's 3 % at the innermost sample radius, 3a, 5a, 10a and in the far field, and its radiation
// damping the exact radiated power within the same 3 %. The draft preset errs 0.11–4.6 %, the most
// for n ≥ 2 at ka ≤ 1 (docs/validation.md, "The extra term and the draft preset"); this model
// matched to 1.9e-3 (docs/validation.md, "A modal model written by another program"). Skipped
// where no python3 has h5py.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "acoustics/analytic_radiators.h"
#include "acoustics/ffat_map.h"
#include "acoustics/spherical_functions.h"
#include "modal/modal_model.h"

using namespace shellsound;
using namespace shellsound::acoustics;
namespace fs = std::filesystem;

namespace {

struct CommandResult {
  int exit_code;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CommandResult run_command(const std::string& command, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const int status = std::system((command + " >" + out.string() + " 2>" + err.string()).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace

TEST(ForeignModalModel, H5pyBreathingSphereGetsExactMapsThroughTheCommandLine) {
  std::string python;
  for (const char* candidate : {"/usr/bin/python3", "python3"})
    if (std::system((std::string(candidate) + " -c 'import h5py, numpy' >/dev/null 2>&1").c_str()) == 0) {
      python = candidate;
      break;
    }
  if (python.empty()) GTEST_SKIP() << "no python3 with h5py and numpy";

  const fs::path dir = fs::temp_directory_path() / ("shellsound_foreign_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string modes = (dir / "sphere.modes.h5").string(), maps_path = (dir / "sphere.ffat.h5").string();
  const std::string script = std::string(SHELLSOUND_SOURCE_DIR) + "/tests/data/write_pulsating_sphere_modes.py";
  const CommandResult written = run_command(python + " " + script + " " + modes, dir);
  ASSERT_EQ(written.exit_code, 0) << written.err;

  const CommandResult info = run_command(std::string(SHELLSOUND_BINARY) + " info " + modes, dir);
  ASSERT_EQ(info.exit_code, 0) << info.err;
  for (const char* want : {"shellsound.modes version 1 (checked: ok)", "write_pulsating_sphere_modes.py",
                           "2562 vertices, 5120 triangles", "1 modes", "shell (closed)"})
    EXPECT_NE(info.out.find(want), std::string::npos) << "missing '" << want << "' in:\n" << info.out;

  const CommandResult transfer = run_command(std::string(SHELLSOUND_BINARY) + " transfer " + modes + " -o " + maps_path + " --preset draft", dir);
  ASSERT_EQ(transfer.exit_code, 0) << transfer.err;
  const FfatMaps maps = read_ffat_file(maps_path);
  ASSERT_EQ(maps.modes.size(), 1u);
  const FfatModeMap& map = maps.modes[0];

  // The file as shellsound reads it: the breathing eigenvalue, a mass-normalized U n̂.
  const ModalModel model = read_modal_model(modes);
  const Material& mat = model.material;
  const double a = 0.1, omega = std::sqrt(2 * mat.youngs_modulus / (mat.density * a * a * (1 - mat.poisson_ratio)));
  EXPECT_NEAR(2 * M_PI * map.frequency_hz, omega, 1e-9 * omega);
  const double U = model.shapes[0].row(0).norm();
  EXPECT_NEAR(U * U * mat.density * mat.thickness * 4 * M_PI * a * a, 1, 5e-3);  // φᵀMφ = 1 (facets: −0.3 % area)

  SphereRadiator sphere;  // u_n = U·Y_0^0 with Y_0^0 = 1/sqrt(4π): the pulsating sphere of amplitude U
  sphere.n = 0;
  sphere.radius = a;
  sphere.displacement = std::sqrt(4 * M_PI) * U;
  const Medium air;
  ASSERT_NEAR(maps.sound_speed, air.sound_speed, 1e-12);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> dirs(400);
  for (auto& d : dirs) d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const double tolerance = 3e-2;
  for (double R : {map.radii.front(), 3 * a, 5 * a, 10 * a}) {
    double err = 0, scale = 0;
    for (const auto& d : dirs) {
      const std::complex<double> exact = exact_pressure(sphere, air, omega, R * d);
      err = std::max(err, std::abs(map.pressure(R * d) - exact));
      scale = std::max(scale, std::abs(exact));
    }
    std::printf("error at R = %.2f a: %.2e\n", R / a, err / scale);
    EXPECT_LE(err / scale, tolerance) << "R = " << R / a << " a";
  }
  double err = 0, scale = 0;
  for (const auto& d : dirs) {
    const auto [theta, phi] = direction_angles(d);
    const std::complex<double> exact = exact_psi(sphere, air, omega, 1, theta, phi);
    err = std::max(err, std::abs(map.psi_at(1, theta, phi) - exact));
    scale = std::max(scale, std::abs(exact));
  }
  const double d_rad_ratio = maps.radiation_damping[0] / exact_radiation_damping(sphere, air, omega);
  std::printf("far-field (Ψ1) error %.2e, d_rad / exact − 1 = %+.2e\n", err / scale, d_rad_ratio - 1);
  EXPECT_LE(err / scale, tolerance) << "far field (Ψ1)";
  EXPECT_NEAR(d_rad_ratio, 1, tolerance);
  fs::remove_all(dir);
}
