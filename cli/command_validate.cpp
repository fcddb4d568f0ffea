// shellsound validate STUDY -o DIR: the validation studies against exact solutions, written as a
// Markdown report (and CSV / PNG where the study has them) in DIR.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "acoustics/transfer.h"
#include "cli/commands.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "meshes/generators.h"
#include "modal/material.h"
#include "modal/modal_model.h"
#include "validation/convergence.h"
#include "validation/fallback_check.h"
#include "validation/scene_transfer_study.h"
#include "validation/nonlinear_backbone.h"
#include "validation/shell_validation.h"
#include "validation/solid_validation.h"
#include "validation/sphere_transfer.h"

namespace shellsound {
namespace {

struct ValidateArgs {
  std::string study, out_dir;
  std::vector<double> edge_lengths = {0.008, 0.004, 0.002};
  int modes = 10;
  double time_cap = 120;  // solids-cost
  double junction_refinement = 0.25;
  double thickness_over_radius = 0.01;
  std::string mass = "lumped", membrane = "cst";
  int geodesic_frequency = 0;  // 0: the 5120-triangle icosphere (4 subdivisions)
  int gmsh_triangles = 10000;
  std::vector<std::string> presets, paths;  // spheres: subsets of the study
  std::vector<double> ka;
  std::vector<int> orders;      // spheres: n values (m as in the study's table)
  int sphere_triangles = 20480; // spheres: the generic path's sphere
  bool extra_term = false;      // spheres: M = n + 2 for every case
  std::string model_path;  // surrogate: an open shell's modal model
  std::vector<std::string> fallback_models, fallback_maps;  // fallback: modal files and their maps
  std::string scene;                       // scene-transfer: the scene ("": the built-in default)
  std::vector<double> budgets;             // scene-transfer: the budgeted variants' seconds per object
  int mode = 0;
  double thickness = 4e-3;
  std::string preset = "standard";
};

}  // namespace

void add_validate_command(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  ValidateArgs& v = *args;
  auto* cmd = app.add_subcommand("validate", "Validation studies against exact solutions, written as a report: "
                                             "shells (spheres, plates), convergence (default can), "
                                             "spheres (acoustic transfer vs exact radiators)");
  cmd->add_option("study", v.study, "shells | convergence | spheres | surrogate | solids | solids-cost | backbone | fallback | scene-transfer")->required();
  cmd->add_option("--presets", v.presets, "spheres: presets to run (default draft standard reference)");
  cmd->add_option("--paths", v.paths, "spheres: mesh paths to run (default shells generic)");
  cmd->add_option("--ka", v.ka, "spheres: ka values (default 0.1 0.5 1 pi 5 10)");
  cmd->add_option("--orders", v.orders, "spheres: orders n to run (default 0 1 2 3; m = 0, 0, 1, 2)")
      ->check(CLI::Range(0, 3));
  cmd->add_option("--sphere-triangles", v.sphere_triangles, "spheres: triangles of the generic path's geodesic sphere")
      ->capture_default_str()
      ->check(CLI::Range(80, 2000000));
  cmd->add_flag("--extra-term", v.extra_term,
                "spheres: fit every case with M = n + 2 terms (one more than the exact field needs) and report the "
                "last term's contribution");
  cmd->add_option("--scene", v.scene, "scene-transfer: the scene (default: the built-in default scene)");
  cmd->add_option("--budgets", v.budgets, "scene-transfer: transfer budgets (s per object) of the budgeted variants (default 100 400 1600)");
  cmd->add_option("--models", v.fallback_models, "fallback: modal files (*.modes.h5)");
  cmd->add_option("--maps", v.fallback_maps, "fallback: their FFAT maps (*.ffat.h5), in the same order");
  cmd->add_option("--model", v.model_path, "surrogate: an open shell's modal model (*.modes.h5)");
  cmd->add_option("--mode", v.mode, "surrogate: the mode to transfer")->capture_default_str();
  cmd->add_option("--thickness", v.thickness, "surrogate: first thickness (m), halved each step")->capture_default_str();
  cmd->add_option("--preset", v.preset, "surrogate: transfer preset")->capture_default_str();
  cmd->add_option("-o,--output", v.out_dir, "report directory")->required();
  cmd->add_option("--edge-lengths", v.edge_lengths, "convergence: edge lengths (m), each half the previous");
  cmd->add_option("--time-cap", v.time_cap, "solids-cost: stop refining P1 past this estimated time per mesh (s; 0: only the 20 GB limit)")
      ->capture_default_str();
  cmd->add_option("--modes", v.modes, "convergence: modes compared")->capture_default_str();
  cmd->add_option("--h-over-r", v.thickness_over_radius, "shells: sphere thickness over radius")
      ->capture_default_str();
  cmd->add_option("--mass", v.mass, "shells: lumped | consistent | averaged")->capture_default_str();
  cmd->add_option("--membrane", v.membrane, "shells, convergence: cst | curved | smoothed")->capture_default_str();
  cmd->add_option("--geodesic-frequency", v.geodesic_frequency,
                  "shells: use a geodesic sphere of 20 k^2 triangles instead of the 4-subdivision icosphere");
  cmd->add_option("--gmsh-triangles", v.gmsh_triangles, "shells: target triangles of the gmsh sphere")
      ->capture_default_str();
  cmd->add_option("--junction-refinement", v.junction_refinement,
                  "convergence: edge length at the can's bottom edge, as a fraction (1 = uniform)")
      ->capture_default_str();
  cmd->callback([args]() {
    const ValidateArgs& v = *args;
    std::filesystem::create_directories(v.out_dir);
    std::string md;
    if (v.study == "shells") {
      const double R = 0.1;
      Material steel = load_material("steel");
      steel.thickness = v.thickness_over_radius * R;
      MeshSize size;
      size.triangles = v.gmsh_triangles;
      std::vector<std::pair<std::string, SphereCheck>> spheres;
      const MassModel mass = parse_mass_model(v.mass);
      const MembraneModel membrane = parse_membrane_model(v.membrane);
      const std::string shell = "R 0.1 m, h " + std::to_string(steel.thickness * 1e3) + " mm, " + v.mass + " mass, " +
                                v.membrane + " membrane";
      const TriMesh ico = v.geodesic_frequency > 0 ? make_geodesic_sphere(R, v.geodesic_frequency) : make_icosphere(R, 4);
      spheres.emplace_back(v.geodesic_frequency > 0 ? "geodesic icosphere, " + shell : "icosphere, " + shell,
                           check_free_sphere(ico, R, steel, mass, membrane));
      spheres.emplace_back("gmsh frontal mesh, " + shell, check_free_sphere(make_sphere(R, size), R, steel, mass, membrane));
      md = shells_validation_markdown(spheres, {check_square_plate(6000), check_circular_plate(6000)});
    } else if (v.study == "convergence") {
      const ConvergenceStudy s = run_can_convergence(v.edge_lengths, v.modes, v.junction_refinement,
                                                         parse_membrane_model(v.membrane));
      md = "# Convergence of the default can's modes\n\n" + convergence_markdown(s);
      write_text_atomically(v.out_dir + "/convergence.csv", convergence_csv(s));
    } else if (v.study == "spheres") {
      SphereStudyOptions o;
      if (!v.presets.empty()) o.presets = v.presets;
      if (!v.ka.empty()) o.ka = v.ka;
      if (!v.orders.empty()) {  // the study's own (n, m) pairs whose n was asked for
        std::vector<std::pair<int, int>> kept;
        for (const auto& nm : o.orders)
          if (std::find(v.orders.begin(), v.orders.end(), nm.first) != v.orders.end()) kept.push_back(nm);
        o.orders = kept;
      }
      o.generic_sphere_triangles = v.sphere_triangles;
      o.extra_term = v.extra_term;
      if (!v.paths.empty()) {
        o.paths.clear();
        for (const auto& p : v.paths) o.paths.push_back(acoustics::parse_mesh_path(p));
      }
      const auto results = run_sphere_study(o);
      md = sphere_study_markdown(results);
      write_text_atomically(v.out_dir + "/spheres.csv", sphere_study_csv(results));
      for (const std::string& png : write_sphere_study_plots(results, v.out_dir))
        md += "\n![error against time](" + std::filesystem::path(png).filename().string() + ")\n";
    } else if (v.study == "surrogate") {
      if (v.model_path.empty()) throw InputError("validate surrogate needs --model", "pass an open shell's *.modes.h5");
      acoustics::TransferOptions o;
      o.preset = acoustics::transfer_preset(v.preset);
      const auto steps = acoustics::surrogate_thickness_study(read_modal_model(v.model_path), v.mode, o, v.thickness);
      md = "# Open-shell surrogate: |p| at 3a against its thickness\n\n" + v.model_path + ", mode " +
           std::to_string(v.mode) + ", preset " + v.preset + "\n\n| thickness (mm) | max change of |p| | unknowns | "
           "time (s) |\n|---|---|---|---|\n";
      for (const auto& s : steps) {
        char line[160];
        std::snprintf(line, sizeof line, "| %.3g | %s | %lld | %.1f |\n", s.thickness * 1e3,
                      s.change < 0 ? "-" : std::to_string(s.change).c_str(), s.unknowns, s.seconds);
        md += line;
      }
    } else if (v.study == "solids") {
      SolidStudyOptions o;
      md = run_solid_study(o);
    } else if (v.study == "solids-cost") {
      md = run_solid_cost_study(v.time_cap);
    } else if (v.study == "backbone") {
      md = run_backbone_report();
    } else if (v.study == "scene-transfer") {
      SceneTransferStudyOptions o;
      o.scene_path = v.scene;
      o.out_dir = v.out_dir;
      if (!v.budgets.empty()) o.budgets = v.budgets;
      md = run_scene_transfer_study(o);
    } else if (v.study == "fallback") {
      const auto rows = run_fallback_check(v.fallback_models, v.fallback_maps);
      md = fallback_check_markdown(rows);
      write_text_atomically(v.out_dir + "/fallback.csv", fallback_check_csv(rows));
    } else {
      throw InputError("unknown study '" + v.study + "'", "use shells, convergence, spheres, surrogate, solids, solids-cost, backbone, fallback or scene-transfer");
    }
    write_text_atomically(v.out_dir + "/" + v.study + ".md", md);
    std::fputs(md.c_str(), stdout);
  });
}

}  // namespace shellsound
