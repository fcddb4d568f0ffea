#pragma once
// What `shellsound transfer` will cost, band by band, before anything is meshed or solved: the
// run's own layout of bands and air meshes (transfer_detail::transfer_layout), each mesh's
// tetrahedra from its size field (estimate_tet_count), and times and memory fitted on the
// default can's run (docs/performance.md, "The transfer cost model", with the command that
// refits them). `shellsound transfer --dry-run` prints it; the planner asks it what maps cost.
#include <string>
#include <vector>

#include "acoustics/transfer_options.h"
#include "modal/modal_model.h"

namespace shellsound::acoustics {

// One factorization band: factorized once, its other frequencies by GMRES on it.
struct BandCost {
  double lo_hz = 0, hi_hz = 0;
  int modes = 0;
  double seconds = 0;  // its factorization, its modes' solves and maps (the first band of a mesh: the mesh too)
};

// One air mesh and the bands it serves.
struct MeshCost {
  double lo_hz = 0, hi_hz = 0;
  int modes = 0;
  int surface_triangles = 0;  // what the air mesh stands on (a remeshed screen: its estimate)
  bool remeshed = false;      // a screen's surface remeshed at screen_size_m
  double screen_size_m = 0;
  long long tetrahedra = 0;   // expected, from the size field
  long long unknowns = 0;
  double mesh_seconds = 0;     // meshing, degrees of freedom, analysis and the air's assembly
  double factor_seconds = 0;   // one factorization
  double gmres_seconds = 0;    // one GMRES mode (lockstep share), with its map, in its top band
  double factor_bytes = 0;     // MUMPS's factors
  double peak_bytes = 0;       // the process while this mesh is solved
  double seconds = 0;          // all its bands
  std::vector<BandCost> bands;
};

struct TransferCost {
  std::vector<MeshCost> meshes;
  int modes = 0;
  double seconds = 0;
  double peak_bytes = 0;
};

// The estimate for transferring every mode of `model` with `options` on this machine's reference
// (the 2-core Debian 12 machine, alone): nothing is meshed, solved or written.
TransferCost estimate_transfer_cost(const ModalModel& model, const TransferOptions& options);

// The table `transfer --dry-run` prints: one row per band, grouped by mesh, and as its last line
// "total: N s, peak X GB".
std::string format_transfer_cost(const TransferCost& cost);

}  // namespace shellsound::acoustics
