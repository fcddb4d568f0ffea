// Scene file v2 and the planner (issue "Scenes"): v1 scenes stay valid; broken scenes fail before
// any computation naming their JSON path; modes above the band are never computed; the
// nonlinear decision flips where the linear peak deflection crosses the documented threshold.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <iterator>
#include <string>

#include "common/error.h"
#include "meshes/generators.h"
#include "meshes/mesh_io.h"
#include "modal/modal_model.h"
#include "modal/shell_modes.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/scene.h"
#include "synthesis/scene_pipeline.h"
#include "tests/scene_test_support.h"

namespace fs = std::filesystem;
using namespace shellsound;
using shellsound_test::fresh_dir;
using shellsound_test::scene_in;

namespace {

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// A small steel plate as a mesh file (0.12 x 0.09 m, about 1200 triangles).
std::string plate_file(const fs::path& dir) {
  MeshSize size;
  size.triangles = 1200;
  const std::string p = (dir / "plate.obj").string();
  write_mesh(make_plate(0.12, 0.09, size), p);
  return p;
}

std::string plate_object(const std::string& effects = R"({"nonlinear": "off", "transfer": "monopole", "max_modes": 30})") {
  return R"({"name": "plate", "mesh": "plate.obj", "kind": "shell", "material": "steel", "thickness": 1e-3, "effects": )" +
         effects + "}";
}

std::string modes_file_in(const fs::path& cache) {
  for (const auto& e : fs::directory_iterator(cache))
    if (e.path().string().find("modes-") != std::string::npos) return e.path().string();
  return "";
}

}  // namespace

TEST(SceneFile, V1ScenesStayValidAndMapToV2) {
  const Scene s = parse_scene(R"({
    "objects": [{"name": "can", "modes": "can.modes.h5", "cubature": "can.cubature.h5", "nonlinear": true}],
    "impacts": [{"object": "can", "time": 0.1, "vertex": 3, "impulse": [0, 0, -0.01]}],
    "listener": {"position": [0.5, 0, 0]}})",
                              "v1.json", "/data");
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].effects.nonlinear, "on");  // "nonlinear": true
  EXPECT_TRUE(s.objects[0].nonlinear);
  EXPECT_EQ(s.objects[0].modes, "/data/can.modes.h5");
  ASSERT_EQ(s.listeners.size(), 1u);  // "listener" is listeners[0]
  EXPECT_EQ(s.listeners[0], Eigen::Vector3d(0.5, 0, 0));
  EXPECT_TRUE(s.impacts[0].has_impulse_vector);
}

TEST(SceneFile, V2ShortestFormParses) {
  const Scene s = parse_scene(R"({
    "objects": [{"name": "can", "mesh": "can.obj", "kind": "shell", "material": "steel", "thickness": 5e-4,
                 "effects": {"nonlinear": "auto", "transfer": "ffat"}}],
    "impacts": [{"object": "can", "time": 0.1, "position": [0.08, 0, 0.2], "speed": 2.0,
                 "impactor": {"radius": 0.004, "material": "glass"}}],
    "drops": [{"object": "can", "time": 1.0, "height": 0.2, "rotation": {"axis": [1, 0, 0], "angle_deg": 90}}],
    "listeners": [{"position": [0.5, 0, 0]}, {"position": [0.5, 0.2, 0]}]})",
                              "v2.json", "");
  EXPECT_EQ(s.objects[0].mesh.file, "can.obj");
  EXPECT_EQ(s.objects[0].effects.transfer, "ffat");
  EXPECT_TRUE(s.impacts[0].has_position);
  EXPECT_DOUBLE_EQ(s.impacts[0].speed, 2.0);
  EXPECT_DOUBLE_EQ(s.impacts[0].impactor.radius, 0.004);
  ASSERT_EQ(s.drops.size(), 1u);
  EXPECT_NEAR(s.drops[0].rotation(2, 1), 1.0, 1e-12);  // 90° about x takes y to z
  EXPECT_EQ(s.listeners.size(), 2u);
}

// Every broken scene: an InputError naming the JSON path, raised before anything is computed (no
// cache directory is created: the plate is a mesh file, read in place).
TEST(SceneFile, InvalidScenesFailBeforeAnyComputationNamingTheJsonPath) {
  const fs::path dir = fresh_dir("invalid_scenes");
  plate_file(dir);
  const std::string impact = R"({"object": "plate", "time": 0.1, "vertex": 5, "impulse": [0, 0, -0.01]})";
  const std::string listener = R"("listeners": [{"position": [0.0, 0.0, 0.5]}])";
  auto scene = [&](const std::string& objects, const std::string& impacts, const std::string& rest) {
    return "{\"duration\": 0.5, \"objects\": [" + objects + "], \"impacts\": [" + impacts + "], " + rest + "}";
  };
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases = {
      {"broken JSON", "{\"objects\": [", "not valid JSON"},
      {"missing objects", R"({"impacts": [], "listener": {"position": [1, 0, 0]}})", "/: missing key 'objects'"},
      {"unknown key", scene(R"({"name": "plate", "mesh": "plate.obj", "material": "steel", "thickness": 1e-3, "colour": 1})", impact, listener),
       "/objects/0: unknown key 'colour'"},
      {"wrong type", scene(R"({"name": "plate", "mesh": "plate.obj", "material": "steel", "thickness": "thin"})", impact, listener),
       "/objects/0/thickness: expected a number"},
      {"thickness in mm", scene(R"({"name": "plate", "mesh": "plate.obj", "material": "steel", "thickness": 0.5})", impact, listener),
       "/objects/0/thickness"},
      {"negative time", scene(plate_object(), R"({"object": "plate", "time": -0.1, "vertex": 5, "impulse": [0, 0, -0.01]})", listener),
       "/impacts/0/time"},
      {"unknown object", scene(plate_object(), R"({"object": "bell", "time": 0.1, "vertex": 5, "impulse": [0, 0, -0.01]})", listener),
       "/impacts/0/object: no object named 'bell'"},
      {"missing impulse", scene(plate_object(), R"({"object": "plate", "time": 0.1, "vertex": 5})", listener),
       "/impacts/0: missing key 'impulse'"},
      {"band above Nyquist", scene(plate_object(R"({"band": [20, 30000]})"), impact, listener),
       "/objects/0/effects/band/1"},
      {"unknown material", scene(R"({"name": "plate", "mesh": "plate.obj", "material": "unobtainium", "thickness": 1e-3})", impact, listener),
       "/objects/0/material"},
      {"vertex out of range", scene(plate_object(), R"({"object": "plate", "time": 0.1, "vertex": 99999, "impulse": [0, 0, -0.01]})", listener),
       "/impacts/0/vertex: vertex 99999 is out of range"},
      {"listener in the map sphere", scene(plate_object(), impact, R"("listeners": [{"position": [0.01, 0.01, 0.01]}])"),
       "/listeners/0/position: the listener is inside object 'plate''s map sphere (centre ("},
      {"no listener", scene(plate_object(), impact, R"("sum": "phase")"), "/: missing key 'listeners'"},
      {"three listeners", scene(plate_object(), impact,
                                R"("listeners": [{"position": [1, 0, 0]}, {"position": [2, 0, 0]}, {"position": [3, 0, 0]}])"),
       "/listeners: expected one or two listeners"},
      {"unknown impactor material", scene(plate_object(), R"({"object": "plate", "time": 0.1, "vertex": 5, "speed": 1, "impactor": {"material": "cheese"}})", listener),
       "/impacts/0/impactor/material"},
      {"vertex on a gmsh-made mesh",
       scene(R"({"name": "can", "mesh": {"generator": "can", "radius": 0.08, "height": 0.2}, "material": "steel", "thickness": 5e-4})",
             R"({"object": "can", "time": 0.1, "vertex": 5, "impulse": 0.01})", listener),
       "/impacts/0/vertex: object 'can' is generated by gmsh"},
      {"listener in a generated can, before meshing",
       scene(R"({"name": "can", "mesh": {"generator": "can", "radius": 0.08, "height": 0.2}, "material": "steel", "thickness": 5e-4})",
             R"({"object": "can", "time": 0.1, "position": [0.08, 0, 0.2], "impulse": 0.01})",
             R"("listeners": [{"position": [0.05, 0.0, 0.1]}])"),
       "/listeners/0/position: the listener is inside object 'can''s map sphere (centre (0, 0, 0.1) m, radius 0.128"},
      {"missing mesh file", scene(R"({"name": "plate", "mesh": "nowhere.obj", "material": "steel", "thickness": 1e-3})", impact, listener),
       "nowhere.obj"},
  };
  for (const auto& c : cases) {
    const fs::path cache = dir / "cache";
    PipelineOptions opt;
    opt.cache_directory = cache.string();
    const auto t0 = std::chrono::steady_clock::now();
    std::string message;
    try {
      write_file(dir / "scene.json", c.text);
      const Scene s = read_scene((dir / "scene.json").string());
      run_scene(s, opt);
    } catch (const InputError& e) {
      message = std::string(e.what()) + " | fix: " + e.fix();
    }
    const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-26s %7.1f ms  %s\n", c.name.c_str(), ms, message.c_str());
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.name << ": " << message;
    EXPECT_FALSE(fs::exists(cache)) << c.name << ": something was computed";
  }
  // The listener message also names the sphere's radius.
  fs::remove_all(dir);
}

// The band's top (and Nyquist) bound the eigen-solve: the modes computed are exactly those below
// it, checked against an independent solve for a few more modes.
TEST(Planner, ModesAboveTheBandAreNeverComputed) {
  const fs::path dir = fresh_dir("planner_band");
  const std::string mesh = plate_file(dir);
  const double top = 2500;
  const Scene s = scene_in(dir, "{\"duration\": 0.05, \"objects\": [" +
                                    plate_object(R"({"nonlinear": "off", "transfer": "monopole", "band": [20, 2500], "max_modes": 500})") +
                                    R"(], "impacts": [{"object": "plate", "time": 0.01, "vertex": 5, "impulse": [0, 0, -0.001]}],
                                    "listeners": [{"position": [0.06, 0.045, 0.5]}]})");
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  const SceneResult r = run_scene(s, opt);
  const ModalModel m = read_modal_model(modes_file_in(dir / "cache"));
  ASSERT_GT(m.num_modes(), 3);
  const double highest = m.frequency_hz(m.num_modes() - 1);
  EXPECT_LE(highest, top);

  TriMesh plate = read_mesh(mesh);
  Material steel = load_material("steel");
  steel.thickness = 1e-3;
  ShellModesOptions more;
  more.solve.num_modes = m.num_modes() + 3;
  const ModalModel ref = compute_shell_modes(plate, steel, false, more);
  std::printf("%d modes computed, highest %.1f Hz; the next (independent solve) %.1f Hz; band top %.0f Hz\n",
              m.num_modes(), highest, ref.frequency_hz(m.num_modes()), top);
  EXPECT_GT(ref.frequency_hz(m.num_modes()), top);  // nothing in the band was left out
  for (int i = 0; i < m.num_modes(); ++i) EXPECT_NEAR(m.frequency_hz(i), ref.frequency_hz(i), 1e-6 * ref.frequency_hz(i));
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].modes, m.num_modes());
  fs::remove_all(dir);
}

// Sweeping the impulse: "auto" turns nonlinear where the peak deflection reaches 0.3 h. The flip
// is compared with the impulse J* at which the struck vertex's linear displacement, rendered
// independently by the synthesis kernel at 96 kHz, peaks at exactly 0.3 h.
TEST(Planner, NonlinearDecisionFlipsWithinTenPercentOfTheThreshold) {
  const fs::path dir = fresh_dir("planner_nonlinear");
  plate_file(dir);
  const int vertex = 40;
  auto scene_text = [&](double J) {
    char imp[300];
    std::snprintf(imp, sizeof imp,
                  R"({"object": "plate", "time": 0.01, "vertex": %d, "impulse": %.9g, "direction": [0, 0, -1], "contact_duration": 0})",
                  vertex, J);
    return "{\"duration\": 0.1, \"objects\": [" + plate_object(R"({"nonlinear": "auto", "transfer": "monopole", "max_modes": 30})") +
           "], \"impacts\": [" + imp + "], \"listeners\": [{\"position\": [0.06, 0.045, 0.5]}]}";
  };
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  opt.plan_only = false;
  opt.force_linear = true;  // computes the modes (the cache's) without training a cubature
  run_scene(scene_in(dir, scene_text(1e-4)), opt);
  const ModalModel m = read_modal_model(modes_file_in(dir / "cache"));
  const double h = 1e-3, threshold = PlannerSettings{}.nonlinear_threshold;

  // Independent reference: u(t) at the vertex per unit impulse along -z, by the linear kernel.
  ModalOscillators osc;
  osc.lambda = m.eigenvalues;
  osc.damping = (m.material.mass_damping + m.material.stiffness_damping * m.eigenvalues.array()).matrix();
  osc.sample_rate = 96000;
  ModalImpulse unit;
  unit.time = 0;
  unit.modal.resize(m.num_modes());
  for (int i = 0; i < m.num_modes(); ++i) unit.modal[i] = -m.shapes[size_t(i)](vertex, 2);
  std::vector<std::vector<double>> u;
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXcd transfer(m.num_modes());
    for (int i = 0; i < m.num_modes(); ++i) transfer[i] = m.shapes[size_t(i)](vertex, c);  // Re{φ q̂} = φ q
    u.push_back(synthesize_linear(osc, {unit}, transfer, 9600));
  }
  double peak = 0;
  for (size_t n = 0; n < u[0].size(); ++n) peak = std::max(peak, std::sqrt(u[0][n] * u[0][n] + u[1][n] * u[1][n] + u[2][n] * u[2][n]));
  const double J_star = threshold * h / peak;

  // The planner's decision (modes cached now, so it is the modal estimate) over a 2 % sweep.
  PipelineOptions plan;
  plan.cache_directory = opt.cache_directory;
  plan.plan_only = true;
  auto nonlinear_at = [&](double J) {
    const SceneResult r = run_scene(scene_in(dir, scene_text(J)), plan);
    for (const auto& step : r.plan.steps)
      if (step.stage == "cubature") return step.action != "skip";
    ADD_FAILURE() << "no cubature step in the plan";
    return false;
  };
  double flip = 0;
  bool before = nonlinear_at(0.25 * J_star);
  EXPECT_FALSE(before);
  for (double J = 0.25 * J_star; J < 4 * J_star; J *= 1.02) {
    const bool now = nonlinear_at(J);
    if (now && !before) {
      flip = J;
      break;
    }
    before = now;
  }
  std::printf("peak deflection per unit impulse %.4g m/(N s); J* = %.4g N s; the decision flips at %.4g N s (%.2f J*)\n",
              peak, J_star, flip, flip / J_star);
  ASSERT_GT(flip, 0);
  EXPECT_NEAR(flip / J_star, 1.0, 0.1);
  EXPECT_TRUE(nonlinear_at(4 * J_star));
  fs::remove_all(dir);
}

// Transfer maps only for the modes the impacts excite within 60 dB of the most excited one,
// counted here independently from the modal impulses; a strike at the plate's centre leaves out
// the modes antisymmetric about it (nodal there). The decision does not depend on the listener.
// "auto" maps by the strike's estimated radiated energy: never a mode the strike cannot excite,
// and the same modes wherever the listener is.
TEST(Planner, TransferMapsOnlyForTheModesTheImpactsExciteWhereverTheListenerIs) {
  const fs::path dir = fresh_dir("planner_maps");
  // A 0.12 x 0.10 m plate on a grid whose every square is cut into four by its centre: the mesh
  // is mirror-symmetric about both centre lines, so the modes odd about either are exactly nodal
  // at the centre vertex.
  {
    const int nx = 12, ny = 10;
    const double hx = 0.01;
    TriMesh g;
    std::vector<Eigen::RowVector3d> V;
    auto grid = [&](int i, int j) { return j * (nx + 1) + i; };
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) V.emplace_back(i * hx, j * hx, 0);
    std::vector<Eigen::RowVector3i> T;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int c = int(V.size());
        V.emplace_back((i + 0.5) * hx, (j + 0.5) * hx, 0);
        const int a = grid(i, j), b = grid(i + 1, j), d = grid(i + 1, j + 1), e = grid(i, j + 1);
        T.emplace_back(a, b, c), T.emplace_back(b, d, c), T.emplace_back(d, e, c), T.emplace_back(e, a, c);
      }
    g.vertices.resize(Eigen::Index(V.size()), 3);
    for (size_t k = 0; k < V.size(); ++k) g.vertices.row(Eigen::Index(k)) = V[k];
    g.triangles.resize(Eigen::Index(T.size()), 3);
    for (size_t k = 0; k < T.size(); ++k) g.triangles.row(Eigen::Index(k)) = T[k];
    write_mesh(g, (dir / "plate.obj").string());
  }
  auto text = [&](const std::string& listener) {
    return "{\"duration\": 0.1, \"objects\": [" +
           plate_object(R"({"nonlinear": "off", "transfer": "auto", "transfer_budget": 1e6, "max_modes": 20})") +
           R"(], "impacts": [{"object": "plate", "time": 0.01, "position": [0.06, 0.05, 0], "impulse": 0.001,
               "direction": [0, 0, -1], "contact_duration": 0}], "listeners": [{"position": )" + listener + "}]}";
  };
  PipelineOptions plan;
  plan.cache_directory = (dir / "cache").string();
  plan.force_linear = true;
  plan.force_monopole = true;  // computes the modes, not the maps
  run_scene(scene_in(dir, text("[0.06, 0.05, 0.5]")), plan);
  const ModalModel m = read_modal_model(modes_file_in(dir / "cache"));
  // The struck vertex is the centre.
  int v = 0;
  for (int i = 1; i < m.mesh.num_vertices(); ++i)
    if ((m.mesh.vertices.row(i) - Eigen::RowVector3d(0.06, 0.05, 0)).norm() < 1e-9) v = i;
  ASSERT_LT((m.mesh.vertices.row(v) - Eigen::RowVector3d(0.06, 0.05, 0)).norm(), 1e-9);
  std::vector<double> e;
  double top = 0;
  for (int i = 0; i < m.num_modes(); ++i) {
    e.push_back(0.5 * std::pow(m.shapes[size_t(i)](v, 2) * 0.001, 2));
    top = std::max(top, e.back());
  }
  int expected = 0;
  for (double x : e) expected += x >= 1e-6 * top;
  // A multiplet (frequencies within 1e-3) is mapped whole: an unexcited mode beside an excited
  // one (1246.0 and 1246.7 Hz here) comes with it.
  int with_partners = 0;
  for (int i = 0; i < m.num_modes(); ++i) {
    bool excited = false;
    for (int j = 0; j < m.num_modes(); ++j)
      excited |= e[size_t(j)] >= 1e-6 * top && std::abs(m.frequency_hz(j) / m.frequency_hz(i) - 1) < 1e-3;
    with_partners += excited;
  }
  plan.force_linear = plan.force_monopole = false;
  plan.plan_only = true;
  auto mapped = [&](const std::string& listener) {
    const SceneResult r = run_scene(scene_in(dir, text(listener)), plan);
    for (const auto& step : r.plan.steps)
      if (step.stage == "transfer") {
        std::printf("%s\n", step.detail.c_str());
        return std::atoi(step.detail.substr(step.detail.find(" for ") + 5).c_str());
      }
    return -1;
  };
  const int here = mapped("[0.06, 0.05, 0.5]"), there = mapped("[-0.4, 0.3, 0.2]");
  std::printf("%d of %d modes excited, %d with their multiplets (planner maps %d; with the listener moved %d)\n", expected,
              m.num_modes(), with_partners, here, there);
  EXPECT_GT(here, 0);
  EXPECT_LE(here, with_partners);  // a nodal mode only beside an excited one of its multiplet
  EXPECT_EQ(there, here);
  EXPECT_LT(expected, m.num_modes());
  fs::remove_all(dir);
}

// `shellsound plan` prints every stage's decision with its reason and an estimate, and computes
// nothing but the (generated) mesh.
TEST(Planner, PlanCommandPrintsDecisionsAndComputesNothing) {
  const fs::path dir = fresh_dir("plan_cli");
  std::ofstream(dir / "scene.json") << R"({"duration": 0.5, "objects": [{"name": "plate",
      "mesh": {"generator": "plate", "a": 0.12, "b": 0.09, "triangles": 800},
      "material": "steel", "thickness": 1e-3, "effects": {"nonlinear": "auto", "transfer": "auto", "band": [20, 5000]}}],
    "impacts": [{"object": "plate", "time": 0.1, "position": [0.03, 0.02, 0], "speed": 2.0}],
    "listeners": [{"position": [0.06, 0.045, 0.5]}]})";
  const std::string out = (dir / "plan.txt").string();
  const std::string cmd = std::string(SHELLSOUND_BINARY) + " plan '" + (dir / "scene.json").string() + "' --cache '" +
                          (dir / "cache").string() + "' > '" + out + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::printf("%s", text.c_str());
  for (const char* stage : {"mesh", "modes", "cubature", "transfer", "synthesis", "because", "estimated time"})
    EXPECT_NE(text.find(stage), std::string::npos) << stage;
  EXPECT_NE(text.find("modes below 5000 Hz"), std::string::npos);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "cache")) {
    ++files;
    EXPECT_NE(e.path().filename().string().rfind("mesh-", 0), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}
