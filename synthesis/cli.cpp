#include "acoustics/ffat_eval.h"
#include "acoustics/transfer.h"
#include "synthesis/cli.h"

#include <algorithm>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"
#include "meshes/tetrahedralize.h"
#include "modal/shell_modes.h"
#include "modal/solid_modes.h"
#include "modal/vtu_writer.h"
#include "synthesis/artifact_info.h"
#include "synthesis/cli_commands.h"
#include "synthesis/synth.h"
#include "validation/sphere_transfer.h"
#include "validation/convergence.h"
#include "validation/nonlinear_backbone.h"
#include "validation/shell_validation.h"
#include "validation/solid_validation.h"

namespace shellsound {
namespace {

// ---- shellsound mesh ----
struct MeshArgs {
  std::string shape, output, algorithm = "frontal";
  double radius = 0.1, height = 0.2, a = 0.3, b = 0.3, depth = 0.05, rim_radius = 0.1, dome_height = 0.02,
         hole_radius = 0.006, edge_length = 0;
  int triangles = 0, subdivisions = 4, frequency = 0;
  double junction_refinement = 1.0;
};

int algorithm_code(const std::string& name) {
  if (name == "frontal") return 6;
  if (name == "delaunay") return 5;
  if (name == "meshadapt") return 1;
  throw InputError("unknown meshing algorithm '" + name + "'", "use frontal (default), delaunay or meshadapt");
}

TriMesh generate_mesh(const MeshArgs& a) {
  ShapeSpec spec;
  spec.shape = a.shape;
  spec.radius = a.radius, spec.height = a.height, spec.a = a.a, spec.b = a.b, spec.depth = a.depth;
  spec.rim_radius = a.rim_radius, spec.dome_height = a.dome_height, spec.hole_radius = a.hole_radius;
  spec.subdivisions = a.subdivisions, spec.frequency = a.frequency;
  spec.size.edge_length = a.edge_length;
  spec.size.triangles = a.triangles;
  spec.size.algorithm = algorithm_code(a.algorithm);
  spec.size.junction_refinement = a.junction_refinement;
  return make_shape(spec);
}

void add_mesh_command(CLI::App& app, MeshArgs& a) {
  auto* cmd = app.add_subcommand("mesh", "Generate a surface mesh (gmsh, metres): sphere, icosphere, plate, disc, "
                                         "can, bowl, cymbal");
  cmd->add_option("shape", a.shape, "sphere | icosphere | plate | disc | can | bowl | cymbal")->required();
  cmd->add_option("--radius", a.radius, "sphere/icosphere/disc/can/cymbal radius (m)")->capture_default_str();
  cmd->add_option("--height", a.height, "can height (m)")->capture_default_str();
  cmd->add_option("--a", a.a, "plate side along x (m)")->capture_default_str();
  cmd->add_option("--b", a.b, "plate side along y (m)")->capture_default_str();
  cmd->add_option("--rim-radius", a.rim_radius, "bowl rim radius (m)")->capture_default_str();
  cmd->add_option("--depth", a.depth, "bowl depth (m)")->capture_default_str();
  cmd->add_option("--dome-height", a.dome_height, "cymbal dome height (m)")->capture_default_str();
  cmd->add_option("--hole-radius", a.hole_radius, "cymbal centre hole radius (m)")->capture_default_str();
  cmd->add_option("--edge-length", a.edge_length, "target edge length (m)");
  cmd->add_option("--triangles", a.triangles, "target triangle count (default 20000)");
  cmd->add_option("--subdivisions", a.subdivisions, "icosphere subdivisions (20*4^s triangles)")->capture_default_str();
  cmd->add_option("--frequency", a.frequency, "icosphere as a geodesic sphere of 20*k^2 triangles (k = 31: 19220)");
  cmd->add_option("--algorithm", a.algorithm, "frontal | delaunay | meshadapt")->capture_default_str();
  cmd->add_option("--junction-refinement", a.junction_refinement,
                  "edge length at creases between faces (the can's bottom edge) as a fraction of the edge length")
      ->capture_default_str();
  cmd->add_option("-o,--output", a.output, "output mesh (.obj or .msh)")->required();
  cmd->callback([&a]() {
    require_writable_output(a.output);
    TriMesh mesh = generate_mesh(a);
    MeshCheckOptions check;
    check.source = a.shape;
    check.units = LengthUnit::m;
    const MeshReport rep = check_and_prepare_mesh(mesh, check);
    write_mesh(mesh, a.output);
    std::printf("%s: %d vertices, %d triangles, %s, area %.6g m^2 -> %s\n", a.shape.c_str(), rep.vertices,
                rep.triangles, rep.closed ? "closed" : "open", rep.area, a.output.c_str());
  });
}

// ---- shellsound modes ----
struct ModesArgs {
  std::string mesh, material = "steel", units, output, vtu_dir, bending = "midedge", mass = "lumped", membrane = "cst";
  double thickness = 1e-3, fmax = 0;
  std::vector<double> band;
  int modes = 0;
  bool require_closed = false;
  CLI::Option* modes_option = nullptr;  // set when --modes was given
  int vtu_count = 10;
  bool modes_given() const { return modes_option && modes_option->count() > 0; }
};

void print_frequency_table(const ModalModel& model, std::FILE* out) {
  std::fprintf(out, "%6s %14s %12s\n", "mode", "frequency_Hz", "residual");
  for (int i = 0; i < model.num_modes(); ++i)
    std::fprintf(out, "%6d %14.4f %12.3e\n", i, model.frequency_hz(i), model.residuals[i]);
}

// --modes N, --fmax F or --band F1 F2 (default: 50 modes), checked.
void set_mode_selection(const ModesArgs& a, EigenSolveOptions& solve) {
  if (a.modes_given()) {
    if (a.modes <= 0) throw InputError("--modes " + std::to_string(a.modes) + ": must be at least 1",
                                       "give the number of elastic modes wanted, e.g. --modes 50");
    solve.num_modes = a.modes;
  }
  if (a.fmax != 0) {
    if (a.fmax < 0) throw InputError("--fmax must be positive", "give a frequency in Hz, e.g. --fmax 5000");
    solve.fmax_hz = a.fmax;
  }
  if (!a.band.empty()) {
    solve.band_lo_hz = a.band[0];
    solve.band_hi_hz = a.band[1];
  }
  if (!a.modes_given() && a.fmax == 0 && a.band.empty()) solve.num_modes = 50;
}

ModalModel run_modes(const ModesArgs& a, const TriMesh& input_mesh, const std::string& source) {
  Material material = load_material(a.material);
  material.thickness = a.thickness;
  validate_material(material, true);
  TriMesh mesh = input_mesh;
  MeshCheckOptions check;
  check.source = source;
  check.require_closed = a.require_closed;
  if (!a.units.empty()) check.units = parse_length_unit(a.units);
  const MeshReport rep = check_and_prepare_mesh(mesh, check);
  spdlog::info("{}: {} vertices, {} triangles, {}, {} component(s)", source, rep.vertices, rep.triangles,
               rep.closed ? "closed" : "open", rep.components);

  ShellModesOptions opt;
  opt.bending = parse_bending_model(a.bending);
  opt.mass = parse_mass_model(a.mass);
  opt.membrane = parse_membrane_model(a.membrane);
  set_mode_selection(a, opt.solve);
  opt.solve.expected_rigid_modes = 6 * rep.components;
  ShellModesReport report;
  ModalModel model = compute_shell_modes(mesh, material, rep.closed, opt, &report);
  spdlog::info("eigen-solve: factorization {:.2f} s, Lanczos {:.2f} s (of which inertia check {:.2f} s), {} rigid "
               "modes removed, max backward error {:.2e}",
               report.solve.factor_seconds, report.solve.lanczos_seconds, report.solve.verify_seconds,
               model.rigid_modes_removed, model.residuals.maxCoeff());
  return model;
}

void write_outputs(const ModalModel& model, const ModesArgs& a) {
  write_modal_model(model, a.output);
  if (!a.vtu_dir.empty()) {
    std::vector<int> which;
    for (int i = 0; i < std::min(a.vtu_count, model.num_modes()); ++i) which.push_back(i);
    write_modes_vtu(model, a.vtu_dir, which);
  }
}

void add_modes_options(CLI::App* cmd, ModesArgs& a) {
  cmd->add_option("--material", a.material, "steel | aluminium | brass | glass | ceramic | abs | polystyrene | wood, "
                                            "or my.json")->capture_default_str();
  cmd->add_option("--thickness", a.thickness, "shell thickness (m)")->capture_default_str();
  auto* modes = cmd->add_option("--modes", a.modes, "number of elastic modes (default 50)");
  cmd->add_option("--fmax", a.fmax, "all modes below this frequency (Hz)")->excludes(modes);
  cmd->add_option("--band", a.band, "all modes in [F1, F2] Hz (shift inside the band)")->expected(2)->excludes(modes);
  cmd->add_option("--bending", a.bending, "midedge (convergent, default) | hinge (reference only)")
      ->capture_default_str();
  cmd->add_option("--mass", a.mass, "lumped (default) | consistent | averaged")->capture_default_str();
  cmd->add_option("--membrane", a.membrane, "cst (constant-strain triangles, default) | curved (quadratic patch through the rest curvature) | smoothed (edge-smoothed strain)")
      ->capture_default_str();
  cmd->add_option("--vtu", a.vtu_dir, "write mode shapes for ParaView into this directory");
  cmd->add_option("--vtu-modes", a.vtu_count, "how many modes --vtu writes")->capture_default_str();
  a.modes_option = modes;
}

void add_modes_command(CLI::App& app, ModesArgs& a) {
  auto* cmd = app.add_subcommand("modes", "Modal analysis of a surface mesh -> *.modes.h5: a thin shell (default), or "
                                          "with --solid the solid it encloses (tetrahedra, deal.II)");
  cmd->add_option("mesh", a.mesh, "surface mesh (.obj, .stl, .ply, .msh)")->required();
  cmd->add_option("--units", a.units, "m | cm | mm: the mesh file's length unit");
  cmd->add_flag("--require-closed", a.require_closed, "refuse an open mesh (for objects that must be closed)");
  cmd->add_option("-o,--output", a.output, "output modal model (*.modes.h5)")->required();
  add_modes_options(cmd, a);
  // Solid options (modal/solid_modes.h, meshes/tetrahedralize.h); kept alive by the callback.
  struct SolidArgs {
    bool solid = false, no_count_check = false;
    int fe_degree = 2, through = 2;
    double max_edge = 0;
  };
  auto sa = std::make_shared<SolidArgs>();
  cmd->add_flag("--solid", sa->solid, "fill the closed surface with tetrahedra and analyse the solid");
  cmd->add_option("--fe-degree", sa->fe_degree, "solid: 2 quadratic (default) | 1 linear (locks in bending)")
      ->capture_default_str();
  cmd->add_option("--max-edge", sa->max_edge, "solid: largest tetrahedron edge (m; default the surface's mean edge)");
  cmd->add_option("--elements-through-thickness", sa->through,
                  "solid: refine the surface so that at least this many elements span every wall")
      ->capture_default_str();
  cmd->add_flag("--no-count-check", sa->no_count_check,
                "solid: skip the inertia count that checks no mode was missed (one simplicial LDL^T of K - lambda M; "
                "on 3-D P2 meshes it costs several times the whole Lanczos solve)");
  cmd->final_callback([&a, sa]() {
    require_writable_output(a.output);
    const TriMesh mesh = read_mesh(a.mesh);
    ModalModel model;
    if (!sa->solid) {
      model = run_modes(a, mesh, a.mesh);
    } else {
      if (sa->fe_degree != 1 && sa->fe_degree != 2)
        throw InputError("--fe-degree " + std::to_string(sa->fe_degree) + ": solids take 1 or 2",
                         "use --fe-degree 2 (quadratic, default) or 1 (linear)");
      if (sa->through < 1) throw InputError("--elements-through-thickness must be at least 1", "e.g. 2 (default)");
      if (sa->max_edge < 0) throw InputError("--max-edge must be positive", "give a length in metres, or leave it out");
      Material material = load_material(a.material);
      material.thickness = 0;
      validate_material(material, false);
      TriMesh surface = mesh;
      MeshCheckOptions check;
      check.source = a.mesh;
      check.require_closed = true;  // a solid is the inside of a closed surface
      if (!a.units.empty()) check.units = parse_length_unit(a.units);
      const MeshReport rep = check_and_prepare_mesh(surface, check);
      spdlog::info("{}: {} vertices, {} triangles, closed, {} component(s)", a.mesh, rep.vertices, rep.triangles,
                   rep.components);
      TetMeshOptions to;
      to.max_edge_length = sa->max_edge;
      to.min_elements_through_thickness = sa->through;
      to.source = a.mesh;
      const TetMesh tet = tetrahedralize(surface, to);
      SolidModesOptions opt;
      opt.fe_degree = sa->fe_degree;
      opt.solve.verify_count = !sa->no_count_check;
      set_mode_selection(a, opt.solve);
      SolidModesReport report;
      model = compute_solid_modes(tet, material, opt, &report);
      spdlog::info("solid: {} tetrahedra, {} unknowns (P{}), mesh {:.2f} s, assembly {:.2f} s, factorization {:.2f} s, "
                   "Lanczos {:.2f} s (of which inertia check {:.2f} s), {} rigid modes removed, max backward error {:.2e}",
                   report.tetrahedra, report.unknowns, opt.fe_degree, tet.seconds, report.assembly_seconds,
                   report.solve.factor_seconds, report.solve.lanczos_seconds, report.solve.verify_seconds,
                   model.rigid_modes_removed,
                   model.residuals.maxCoeff());
    }
    write_outputs(model, a);
    print_frequency_table(model, stdout);
    std::printf("wrote %s (%d modes, %d rigid removed)\n", a.output.c_str(), model.num_modes(),
                model.rigid_modes_removed);
  });
}

// ---- shellsound demo: the main job on the built-in default object ----
struct DemoArgs {
  std::string out_dir = "out/demo";
  int triangles = 20000;
  bool scene_only_strike = false;
  ModesArgs modes;
};

void add_demo_command(CLI::App& app, DemoArgs& d) {
  auto* cmd = app.add_subcommand("demo", "The main job on the default object: a steel can (r 0.08 m, h 0.2 m, open "
                                         "top, wall 0.5 mm, ~20k triangles): mesh, modes, frequency table, a struck sound (WAV)");
  cmd->add_option("-o,--output", d.out_dir, "output directory")->capture_default_str();
  cmd->add_option("--triangles", d.triangles, "target triangle count")->capture_default_str();
  cmd->add_flag("--strike-only", d.scene_only_strike, "stop after the single strike (skip the default scene)");
  d.modes.thickness = 5e-4;
  add_modes_options(cmd, d.modes);
  cmd->final_callback([&d]() {
    std::filesystem::create_directories(d.out_dir);
    const std::string mesh_path = d.out_dir + "/can.obj";
    d.modes.output = d.out_dir + "/can.modes.h5";
    require_writable_output(d.modes.output);
    const double t0 = wall_seconds();
    MeshSize size;
    size.triangles = d.triangles;
    TriMesh mesh = make_can(0.08, 0.2, size);
    write_mesh(mesh, mesh_path);
    const ModalModel model = run_modes(d.modes, mesh, "default can");
    write_outputs(model, d.modes);
    std::printf("default object: steel can, radius 0.08 m, height 0.2 m, open top, wall %.2g m, %d triangles\n",
                d.modes.thickness, mesh.num_triangles());
    print_frequency_table(model, stdout);
    // The sound of the v1 strike scene: one strike on the rim, linear, monopole model.
    const std::string scene_path = d.out_dir + "/can.scene.json", wav_path = d.out_dir + "/can.wav";
    write_strike_scene(model, "can.modes.h5", scene_path);
    const SynthOutput strike = run_synth(scene_path, wav_path, SynthOptions{"", PlannerSettings{}, false, false});
    std::printf("wrote %s, %s, %s and %s in %.1f s\n%s", mesh_path.c_str(), d.modes.output.c_str(), scene_path.c_str(),
                wav_path.c_str(), wall_seconds() - t0, describe(strike.variants.at(0).result).c_str());
    if (d.scene_only_strike) return;
    // The main job: the built-in default scene (the can struck softly, then hard; a dropped bowl),
    // planned, computed through the cache in out/demo/cache, and rendered with its report.
    const double t1 = wall_seconds();
    const std::string default_scene = d.out_dir + "/default.scene.json", default_wav = d.out_dir + "/default.wav";
    write_atomically(default_scene, [&](const std::string& tmp) {
      std::ofstream f(tmp);
      f << default_scene_json();
      if (!f) throw InputError(default_scene + ": cannot write", "choose a writable output directory");
    });
    SynthOptions so;
    so.cache_directory = d.out_dir + "/cache";
    std::printf("\ndefault scene %s, plan:\n%s", default_scene.c_str(), plan_scene(default_scene, so).describe().c_str());
    std::fflush(stdout);
    const SynthOutput out = run_synth(default_scene, default_wav, so);
    std::printf("%s", describe(out.variants.at(0).result).c_str());
    for (const auto& f : out.files) std::printf("wrote %s\n", f.c_str());
    std::printf("default scene in %.1f s (main job %.1f s)\n", wall_seconds() - t1, wall_seconds() - t0);
  });
}

void add_info_command(CLI::App& app, std::string& path) {
  auto* cmd = app.add_subcommand("info", "Check an artifact (*.h5) against its schema and summarize it");
  cmd->add_option("file", path, "artifact file")->required();
  cmd->callback([&path]() { std::cout << describe_artifact(path); });
}

// ---- shellsound transfer obj.modes.h5 -o obj.ffat.h5 ----
struct TransferArgs {
  std::string modes_path, out_path, preset = "standard", mesh_path = "auto", solver = "zmumps", vtu_dir;
  std::string pml_profile = "bermudez", open_shell = "screen";
  std::vector<int> vtu_modes, only_modes;
  int terms = 0, stop_after = 0, band_iterations = -1;
  double surrogate_thickness = 0, band_width = -1, band_tolerance = -1;
};

void add_transfer_command(CLI::App& app, TransferArgs& t) {
  auto* cmd = app.add_subcommand("transfer", "Acoustic transfer of every mode (FEM + PML, FFAT maps) -> *.ffat.h5; "
                                             "`mpirun -np N shellsound transfer ...` spreads the modes over ranks");
  cmd->add_option("modes", t.modes_path, "modal model (*.modes.h5)")->required();
  cmd->add_option("-o,--output", t.out_path, "output FFAT maps (*.ffat.h5)")->required();
  cmd->add_option("--preset", t.preset, "draft | standard | reference | standard-direct | naive (the benchmark baseline)")->capture_default_str();
  cmd->add_option("--mesh-path", t.mesh_path, "auto | generic (gmsh tetrahedra) | shells (concentric hexes)")
      ->capture_default_str();
  cmd->add_option("--solver", t.solver, "zmumps (complex symmetric LDL^T) | umfpack (LU)")->capture_default_str();
  cmd->add_option("--pml-profile", t.pml_profile, "bermudez | polynomial")->capture_default_str();
  cmd->add_option("--terms", t.terms, "FFAT terms M (0: chosen per mode by the fit residual)")->capture_default_str();
  cmd->add_option("--vtu", t.vtu_dir, "write |p|, Re p, Im p of the solves to this directory (ParaView)");
  cmd->add_option("--vtu-modes", t.vtu_modes, "with --vtu: only these modes (default all)");
  cmd->add_option("--stop-after", t.stop_after,
                  "stop after this many newly solved modes, keeping them in OUT.partial/ for a rerun to reuse");
  cmd->add_option("--modes", t.only_modes,
                  "solve only these modes (and the degenerate partners sharing their solve), keeping them in "
                  "OUT.partial/; OUT is written once every mode is there");
  cmd->add_option("--band-width", t.band_width,
                  "modes within (1 + W) of a band's lowest frequency share one mesh and one factorization (default: "
                  "the preset's, 0.05; 0: one per frequency)");
  cmd->add_option("--band-iterations", t.band_iterations,
                  "GMRES iterations a band's other frequencies may take on its factorization before they are "
                  "factorized themselves (default: the preset's, 40; 0: factorize every frequency on the band's mesh)");
  cmd->add_option("--band-tolerance", t.band_tolerance,
                  "the relative residual GMRES must reach on a band's factorization (default: the preset's)");
  cmd->add_option("--open-shell", t.open_shell,
                  "open shells: screen (two-sided, the default) | surrogate (thickened, for comparison)")
      ->capture_default_str();
  cmd->add_option("--surrogate-thickness", t.surrogate_thickness,
                  "with --open-shell surrogate: its thickness in metres (0: 2 % of the bounding radius)");
  cmd->callback([&t]() {
    acoustics::TransferOptions o;
    o.preset = acoustics::transfer_preset(t.preset);
    if (t.pml_profile == "polynomial") o.preset.pml_profile = acoustics::PmlProfile::polynomial;
    else if (t.pml_profile != "bermudez")
      throw InputError("unknown PML profile '" + t.pml_profile + "'", "use --pml-profile bermudez or polynomial");
    o.mesh_path = acoustics::parse_mesh_path(t.mesh_path);
    if (t.solver == "umfpack") o.solver = acoustics::LinearSolverKind::umfpack;
    else if (t.solver != "zmumps") throw InputError("unknown solver '" + t.solver + "'", "use --solver zmumps or umfpack");
    if (t.terms < 0) throw InputError("--terms must be >= 0", "give M >= 1, or 0 to choose per mode");
    o.terms = t.terms;
    o.vtu_dir = t.vtu_dir;
    o.vtu_modes = t.vtu_modes;
    o.stop_after = t.stop_after;
    o.only_modes = t.only_modes;
    if (t.open_shell != "screen" && t.open_shell != "surrogate")
      throw InputError("unknown --open-shell '" + t.open_shell + "'", "use --open-shell screen or surrogate");
    o.open_shell_surrogate = t.open_shell == "surrogate";
    if (!(t.surrogate_thickness >= 0))
      throw InputError("--surrogate-thickness must be >= 0 (metres)", "give the thickness in metres, or 0 for the default");
    o.surrogate_thickness = t.surrogate_thickness;
    if (t.band_width != -1) {
      if (!(t.band_width >= 0) || !std::isfinite(t.band_width))
        throw InputError("--band-width must be >= 0 (a relative frequency width)", "give e.g. 0.05, or 0 for no bands");
      o.preset.band_width = t.band_width;
    }
    if (t.band_iterations != -1) {
      if (t.band_iterations < 0)
        throw InputError("--band-iterations must be >= 0", "give e.g. 40, or 0 to factorize every frequency");
      o.preset.band_max_iterations = t.band_iterations;
    }
    if (t.band_tolerance != -1) {
      if (!(t.band_tolerance > 0 && t.band_tolerance < 1))
        throw InputError("--band-tolerance must be in (0, 1)", "give a relative residual such as 1e-12");
      o.preset.band_tolerance = t.band_tolerance;
    }
    acoustics::run_transfer(t.modes_path, t.out_path, o);
  });
}

// ---- shellsound ffat-eval obj.ffat.h5 --points points.csv -o values.csv ----
struct FfatEvalArgs {
  std::string ffat_path, points_path, out_path;
  int mode = -1;
};

void add_ffat_eval_command(CLI::App& app, FfatEvalArgs& e) {
  auto* cmd = app.add_subcommand("ffat-eval", "Evaluate FFAT maps at points: x,y,z rows (m) -> x,y,z,mode,re,im,abs");
  cmd->add_option("ffat", e.ffat_path, "FFAT maps (*.ffat.h5)")->required();
  cmd->add_option("--points", e.points_path, "CSV with header and x,y,z rows (metres)")->required();
  cmd->add_option("--mode", e.mode, "one mode index (default: all)");
  cmd->add_option("-o,--output", e.out_path, "output CSV")->required();
  cmd->callback([&e]() { acoustics::ffat_eval_csv(e.ffat_path, e.points_path, e.mode, e.out_path); });
}

// ---- shellsound validate <study> -o DIR ----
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
  int mode = 0;
  double thickness = 4e-3;
  std::string preset = "standard";
};

void write_text(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw InputError("cannot write " + path, "check the output directory");
    std::fputs(text.c_str(), f);
    std::fclose(f);
  });
}

void add_validate_command(CLI::App& app, ValidateArgs& v) {
  auto* cmd = app.add_subcommand("validate", "Validation studies against exact solutions, written as a report: "
                                             "shells (spheres, plates), convergence (default can), "
                                             "spheres (acoustic transfer vs exact radiators)");
  cmd->add_option("study", v.study, "shells | convergence | spheres | surrogate | solids | solids-cost | backbone")->required();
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
  cmd->callback([&v]() {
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
      write_text(v.out_dir + "/convergence.csv", convergence_csv(s));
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
      write_text(v.out_dir + "/spheres.csv", sphere_study_csv(results));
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
    } else {
      throw InputError("unknown study '" + v.study + "'", "use shells, convergence, spheres, surrogate, solids, solids-cost or backbone");
    }
    write_text(v.out_dir + "/" + v.study + ".md", md);
    std::fputs(md.c_str(), stdout);
  });
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"shellsound: the sound of struck objects from their shape and material"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("shellsound ") + SHELLSOUND_VERSION);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace | debug | info | warn | error | off")->capture_default_str();
  app.parse_complete_callback([&log_level]() { set_log_level(log_level); });

  MeshArgs mesh_args;
  ModesArgs modes_args;
  DemoArgs demo_args;
  std::string info_path;
  ValidateArgs validate_args;
  add_validate_command(app, validate_args);
  add_mesh_command(app, mesh_args);
  add_modes_command(app, modes_args);
  add_demo_command(app, demo_args);
  add_info_command(app, info_path);
  TransferArgs transfer_args;
  add_transfer_command(app, transfer_args);
  FfatEvalArgs ffat_eval_args;
  add_ffat_eval_command(app, ffat_eval_args);
  add_cubature_command(app);
  add_synth_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n  fix: %s\n", e.problem().c_str(), e.fix().c_str());
    return 2;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "error (numerical): %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
  return 0;
}

}  // namespace shellsound
