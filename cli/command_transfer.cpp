// shellsound transfer obj.modes.h5 -o obj.ffat.h5: the acoustic transfer of every mode (FEM + PML,
// FFAT maps); `mpirun -np N shellsound transfer ...` spreads the modes over ranks.
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/transfer.h"
#include "acoustics/transfer_cost.h"
#include "cli/commands.h"
#include "common/error.h"

namespace shellsound {
namespace {

struct TransferArgs {
  std::string modes_path, out_path, preset = "standard", mesh_path = "auto", solver = "zmumps", vtu_dir;
  std::string pml_profile = "bermudez", open_shell = "screen";
  std::vector<int> vtu_modes, only_modes;
  int terms = 0, stop_after = 0, band_iterations = -1;
  bool dry_run = false;
  double surrogate_thickness = 0, band_width = -1, band_tolerance = -1, mesh_band_ratio = -1;
};

}  // namespace

void add_transfer_command(CLI::App& app) {
  auto args = std::make_shared<TransferArgs>();
  TransferArgs& t = *args;
  auto* cmd = app.add_subcommand("transfer", "Acoustic transfer of every mode (FEM + PML, FFAT maps) -> *.ffat.h5; "
                                             "`mpirun -np N shellsound transfer ...` spreads the modes over ranks");
  cmd->add_option("modes", t.modes_path, "modal model (*.modes.h5)")->required();
  cmd->add_option("-o,--output", t.out_path, "output FFAT maps (*.ffat.h5); with --dry-run, not written");
  cmd->add_flag("--dry-run", t.dry_run,
                "print the bands, their meshes' unknowns and the estimated seconds and memory of each, and the "
                "total; nothing is solved and no file is written (docs/performance.md, \"The transfer cost model\")");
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
                  "modes within (1 + W) of a band's lowest frequency share one factorization (default: the "
                  "preset's, 0.05; 0: one per frequency)");
  cmd->add_option("--mesh-band-ratio", t.mesh_band_ratio,
                  "bands whose highest frequencies are within this ratio of the first's share one air mesh (default: "
                  "the preset's, 1.3; 1: one mesh per band)");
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
  cmd->callback([args]() {
    const TransferArgs& t = *args;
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
    if (t.mesh_band_ratio != -1) {
      if (!(t.mesh_band_ratio >= 1) || !std::isfinite(t.mesh_band_ratio))
        throw InputError("--mesh-band-ratio must be >= 1 (a ratio of frequencies)",
                         "give e.g. 1.3, or 1 for one mesh per band");
      o.preset.mesh_band_ratio = t.mesh_band_ratio;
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
    if (t.dry_run) {
      const ModalModel model = read_modal_model(t.modes_path);
      std::cout << acoustics::format_transfer_cost(acoustics::estimate_transfer_cost(model, o)) << std::flush;
      return;
    }
    if (t.out_path.empty())
      throw InputError("transfer needs -o/--output (the FFAT maps to write)", "give -o OUT.ffat.h5, or --dry-run");
    acoustics::run_transfer(t.modes_path, t.out_path, o);
  });
}

}  // namespace shellsound
