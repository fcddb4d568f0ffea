// The transfer command (transfer.h, run_transfer): the modes grouped into frequency groups and
// bands, the bands spread over the MPI ranks, each finished mode kept in the sidecar
// `out_path.partial/` and reused by a rerun with the same arguments, --modes, and the output
// written by rank 0 once every mode is there.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "acoustics/open_shell_surrogate.h"
#include "acoustics/source_hash.h"
#include "acoustics/surface_field.h"
#include "acoustics/transfer.h"
#include "acoustics/transfer_internal.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/h5.h"
#include "common/log.h"
#include "common/mpi_session.h"

namespace shellsound::acoustics {

namespace fs = std::filesystem;
using cplx = std::complex<double>;

namespace {

// The algorithm's revision, raised whenever a change alters the maps computed from the same
// arguments, so that a sidecar of older code is recomputed rather than reused. 2: the fit
// weighted per radius; 3: up to highest_degree + 1 terms (multipole sampling) where the
// preset's terms fail; 4: the generic PML capped in wavelengths at high ka; 5: frequency bands
// (one mesh, one factorization, GMRES near it); 6: a forced M's map starts where the degrees ≥ M
// are below the fit tolerance; 7: the shells path's expansion drops the degrees finer than its
// cube sphere resolves; 8: the air's K − k²M assembled once per mesh (the maps move by round-off,
// 1e-12, but a resumed run must not mix the two); 9: METIS's pivot order, lockstep GMRES, and
// bands that share one air mesh (mesh_band_ratio); 10: compact maps (bicubic subgrids in float32).
constexpr int kTransferAlgorithmRevision = 10;

// Identity of the code and arguments a finished mode depends on: a rerun reuses a sidecar mode
// only when this matches.
std::string options_key(const TransferOptions& o, const std::string& source_sha) {
  const TransferPreset& p = o.preset;
  std::ostringstream s;
  s.precision(17);
  s << "revision " << kTransferAlgorithmRevision << '|' << source_sha << '|' << p.name << '|' << p.fe_degree << '|'
    << p.points_per_wavelength << '|'
    << p.max_layer_ratio << '|' << p.angular_points_per_order << '|' << p.min_cells_per_cube_edge << '|'
    << p.sample_inner << '|' << p.sample_outer << '|' << p.sample_radii << '|' << p.max_terms << '|'
    << p.fit_tolerance << '|' << p.band_width << '|' << p.mesh_band_ratio << '|' << p.band_max_iterations << '|' << p.band_tolerance << '|' << p.pml_gap << '|' << p.pml_thickness << '|' << p.pml_layers << '|' << p.generic_pml_layers << '|' << p.generic_pml_wavelengths << '|' << p.generic_pml_max_wavelengths << '|' << p.free_edge_ratio << '|' << o.keep_object_triangles << '|'
    << to_string(p.pml_profile) << '|' << p.angular_tolerance << '|' << p.max_grid_refinements << '|' << p.compact_tolerance << '|' << p.uniform_layers << '|' << to_string(o.mesh_path) << '|'
    << to_string(o.solver) << '|' << o.terms << '|' << o.open_shell_surrogate << '|' << o.surrogate_thickness << '|' << o.medium.sound_speed << '|' << o.medium.air_density << '|' << o.seed;
  return s.str();
}

std::string sidecar_mode_path(const std::string& dir, int i) {
  char name[32];
  std::snprintf(name, sizeof name, "mode_%05d.h5", i);
  return (fs::path(dir) / name).string();
}

bool read_sidecar_mode(const std::string& path, const std::string& key, FfatModeMap* map, double* damping) {
  if (!fs::exists(path)) return false;
  try {
    const h5::File f = h5::File::open_read(path);
    if (!f.has_attr("/", "options_key") || f.attr_string("/", "options_key") != key) return false;
    *map = read_ffat_mode(f, 0);
    *damping = f.attr_double("/", "radiation_damping");
    return true;
  } catch (const std::exception&) {
    return false;  // a damaged sidecar mode is recomputed
  }
}

// The modal model's modes can radiate: there are some, each at a positive finite frequency with
// a finite shape; and an open shell's surface has free edges. Checked before anything is written.
void check_modal_model(const ModalModel& model, const std::string& modes_path) {
  const int r = model.num_modes();
  if (r == 0) throw InputError(modes_path + ": the modal model has no modes", "compute modes with `shellsound modes`");
  for (int i = 0; i < r; ++i) {
    const double f = model.frequency_hz(i);
    if (!(f > 0) || !std::isfinite(f))
      throw InputError(modes_path + ": mode " + std::to_string(i) + " has frequency " + std::to_string(f) +
                           " Hz (zero, negative or NaN)",
                       "remove rigid and invalid modes from /modes (a free body's 6 rigid modes must not be stored)");
    if (!model.shapes[size_t(i)].allFinite())
      throw InputError(modes_path + ": mode " + std::to_string(i) + " has NaN or infinite entries in /modes/shapes",
                       "recompute the modal model");
  }
  if (!model.closed && build_edge_topology(model.mesh).num_boundary_edges == 0)
    throw InputError(modes_path + ": the model says the shell is open (/mesh closed = false), but its surface is closed",
                     "fix the flag (a closed surface radiates from its outside only), or give the open shell's mesh");
}

// The sidecar directory, made if missing. It belongs to one modal model (its sha256 in the
// manifest): refuse to mix.
void open_sidecar(const std::string& sidecar, const std::string& sha) {
  fs::create_directories(sidecar);
  const std::string manifest = (fs::path(sidecar) / "source_modes_sha256").string();
  if (fs::exists(manifest)) {
    std::ifstream in(manifest);
    std::string old;
    in >> old;
    if (old != sha)
      throw InputError(sidecar + " holds modes of a different modal model (sha256 " + old.substr(0, 12) +
                           "..., this one " + sha.substr(0, 12) + "...)",
                       "delete " + sidecar + " or write to another output path");
  } else {
    write_atomically(manifest, [&](const std::string& tmp) { std::ofstream(tmp) << sha << '\n'; });
  }
}

// Degenerate multiplets (eigenvalues equal to 1e-8, i.e. wavenumbers to 5e-9) are one frequency
// group, solved at its first mode's frequency. Mode indices, ascending.
std::vector<std::vector<int>> frequency_groups(const ModalModel& model) {
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < model.num_modes(); ++i) {
    if (groups.empty() || std::abs(model.eigenvalues[i] - model.eigenvalues[groups.back().front()]) >
                              1e-8 * model.eigenvalues[i])
      groups.emplace_back();
    groups.back().push_back(i);
  }
  return groups;
}

// Consecutive groups within (1 + band_width) of a band's lowest frequency are one band
// (transfer_band: one mesh, one factorization). Group indices.
std::vector<std::vector<size_t>> frequency_bands(const ModalModel& model, const std::vector<std::vector<int>>& groups,
                                                 double band_width) {
  std::vector<std::vector<size_t>> bands;
  for (size_t g = 0; g < groups.size(); ++g) {
    if (bands.empty() || model.frequency_hz(groups[g].front()) >
                             (1 + band_width) * model.frequency_hz(groups[bands.back().front()].front()))
      bands.emplace_back();
    bands.back().push_back(g);
  }
  return bands;
}

// Consecutive bands whose highest frequencies are within mesh_band_ratio of the first one's
// share an air mesh (transfer_band's factorization bands), where each of them on its own would
// keep the object's triangles (own_triangles(b)): a remeshed screen's surface follows its band's
// structural wavelength, and a coarse band on a finer band's surface costs more than its own
// mesh. Band indices. Made from the whole modal model, never from the modes chosen, so that
// --modes and MPI ranks mesh as a full run does.
std::vector<std::vector<size_t>> mesh_bands(const ModalModel& model, const std::vector<std::vector<int>>& groups,
                                            const std::vector<std::vector<size_t>>& bands, double ratio,
                                            const std::function<bool(size_t)>& own_triangles) {
  auto top_hz = [&](size_t b) { return model.frequency_hz(groups[bands[b].back()].back()); };
  std::vector<std::vector<size_t>> meshes;
  for (size_t b = 0; b < bands.size(); ++b) {
    const bool joins = !meshes.empty() && top_hz(b) <= ratio * top_hz(meshes.back().front()) && own_triangles(b) &&
                       own_triangles(meshes.back().front());
    if (!joins) meshes.emplace_back();
    meshes.back().push_back(b);
  }
  return meshes;
}

}  // namespace

namespace transfer_detail {

double TransferLayout::band_structural_wavelength(size_t band) const {
  double shortest = HUGE_VAL;
  for (size_t g : bands[band])
    for (int i : groups[g]) shortest = std::min(shortest, structural_wavelength[size_t(i)]);
  return shortest;
}

TransferLayout transfer_layout(const ModalModel& model, const Radiator& radiator, const TransferOptions& options) {
  TransferLayout layout;
  layout.groups = frequency_groups(model);
  layout.bands = frequency_bands(model, layout.groups, options.preset.band_width);
  const int r = model.num_modes();
  layout.structural_wavelength.assign(size_t(r), 0.0);
  if (radiator.open_screen)
    for (int i = 0; i < r; ++i)
      layout.structural_wavelength[size_t(i)] = modal_surface_wavelength(model.mesh, model.shapes[size_t(i)]);
  auto own_triangles = [&](size_t b) {
    const double omega_top = std::sqrt(model.eigenvalues[layout.groups[layout.bands[b].back()].front()]);
    return screen_surface_size(radiator, omega_top, layout.band_structural_wavelength(b), options) == 0;
  };
  layout.meshes =
      mesh_bands(model, layout.groups, layout.bands, std::max(1.0, options.preset.mesh_band_ratio), own_triangles);
  return layout;
}

}  // namespace transfer_detail

void run_transfer(const std::string& modes_path, const std::string& out_path, const TransferOptions& options,
                  TransferReport* report) {
  TransferReport local;
  if (!report) report = &local;
  *report = TransferReport();
  require_writable_output(out_path);
  const ModalModel model = read_modal_model(modes_path);
  const int r = model.num_modes();
  check_modal_model(model, modes_path);
  // What radiates: the closed surface itself; an open shell's mid-surface as a two-sided screen
  // (each face sees φ·n with its own normal); or its thickened surrogate carrying the mid-surface
  // displacements.
  const bool use_surrogate = !model.closed && options.open_shell_surrogate;
  ThickenedShell surrogate;
  double surrogate_t = 0;
  if (use_surrogate) {
    const double t = surrogate_t = options.surrogate_thickness > 0 ? options.surrogate_thickness
                                                     : 0.02 * make_radiator(model.mesh).bounding_radius;
    surrogate = thicken_open_shell(model.mesh, t);
    spdlog::warn("transfer: open shell: both faces radiate through a surrogate {:.3g} mm thick ({} triangles); "
                 "its error is O(t^0.8) (+3 % at 2 % of the radius on the oscillating disk, docs/validation.md, \"The thickened surrogate\")",
                 t * 1e3, surrogate.surface.num_triangles());
  } else if (!model.closed) {
    spdlog::info("transfer: open shell: both faces radiate, the mid-surface meshed as a two-sided screen");
  }
  const TriMesh& surface = use_surrogate ? surrogate.surface : model.mesh;
  const Radiator radiator = make_radiator(surface);
  const SurfaceLocator locator(surface, use_surrogate ? surrogate.flux_scale : std::vector<double>());
  auto shape_on_surface = [&](int i) {
    if (!use_surrogate) return model.shapes[size_t(i)];
    RowMatrixX3d s(surface.num_vertices(), 3);
    for (int v = 0; v < surface.num_vertices(); ++v)
      s.row(v) = model.shapes[size_t(i)].row(surrogate.source_vertex[size_t(v)]);
    return s;
  };
  const std::string sha = source_modes_sha256(model);
  const std::string key = options_key(options, sha);
  const std::string sidecar = out_path + ".partial";
  const int rank = mpi_rank(), size = mpi_size();
  if (rank == 0) open_sidecar(sidecar, sha);
  mpi_barrier();

  // Meshes (each for one or more bands), not modes, are spread over the ranks.
  const transfer_detail::TransferLayout layout = transfer_detail::transfer_layout(model, radiator, options);
  const std::vector<std::vector<int>>& groups = layout.groups;
  const std::vector<std::vector<size_t>>& bands = layout.bands;
  const std::vector<std::vector<size_t>>& meshes = layout.meshes;
  for (int i : options.only_modes)
    if (i < 0 || i >= r)
      throw InputError("--modes " + std::to_string(i) + ": " + modes_path + " has modes 0.." + std::to_string(r - 1),
                       "pick mode indices below " + std::to_string(r));
  // --modes: a group is solved when it holds a chosen mode (its other modes share the solve).
  auto group_chosen = [&](size_t g) {
    if (options.only_modes.empty()) return true;
    for (int i : groups[g])
      if (std::find(options.only_modes.begin(), options.only_modes.end(), i) != options.only_modes.end()) return true;
    return false;
  };
  // The groups of mesh m, with the factorization band of each.
  auto mesh_groups = [&](size_t m) {
    std::vector<std::pair<size_t, int>> out;
    for (size_t j = 0; j < meshes[m].size(); ++j)
      for (size_t g : bands[meshes[m][j]]) out.emplace_back(g, int(j));
    return out;
  };
  int mine = 0;
  for (size_t m = size_t(rank); m < meshes.size(); m += size_t(size))
    for (const auto& [g, fb] : mesh_groups(m))
      if (group_chosen(g)) mine += int(groups[g].size());
  spdlog::info("transfer: {} modes in {} frequency groups, {} bands (width {:g}) on {} air meshes (ratio {:g}), "
               "rank {} of {} solves meshes {}, {}, ... ({} modes)",
               r, groups.size(), bands.size(), options.preset.band_width, meshes.size(), options.preset.mesh_band_ratio,
               rank, size, rank, rank + size, mine);
  Progress progress("transfer", mine, 0.0);
  const double rho = options.medium.air_density;
  for (size_t m = size_t(rank); m < meshes.size(); m += size_t(size)) {
    // The mesh's every mode sizes it; the chosen ones not in the sidecar are solved.
    const std::vector<std::pair<size_t, int>> members = mesh_groups(m);
    std::vector<int> modes;
    std::vector<char> solve;
    int reused = 0;
    for (const auto& [g, fb] : members)
      for (int i : groups[g]) {
        modes.push_back(i);
        FfatModeMap cached;
        double damping = 0;
        const bool chosen = group_chosen(g);
        const bool done = chosen && read_sidecar_mode(sidecar_mode_path(sidecar, i), key, &cached, &damping);
        reused += done;
        solve.push_back(chosen && !done);
      }
    report->reused += reused;
    if (std::find(solve.begin(), solve.end(), 1) == solve.end()) {
      if (reused > 0) progress.update(report->reused + report->solved);
      continue;
    }
    if (options.stop_after > 0 && report->solved >= options.stop_after) {
      spdlog::info("transfer: stopped after {} new modes as asked; rerun to finish ({} is kept)", report->solved,
                   sidecar);
      break;
    }
    TransferBand band;
    band.solve = solve;
    band.structural_wavelength = HUGE_VAL;  // the band's shortest
    std::vector<std::shared_ptr<const RowMatrixX3d>> shapes;
    for (const auto& [g, fb] : members)
      for (int i : groups[g]) {
        band.factor_band.push_back(fb);
        shapes.push_back(std::make_shared<const RowMatrixX3d>(shape_on_surface(i)));
        const RowMatrixX3d* shape = shapes.back().get();
        band.omegas.push_back(std::sqrt(model.eigenvalues[groups[g].front()]));  // the group's frequency
        const double w = std::sqrt(model.eigenvalues[i]);
        // ∂p/∂n_body = ρ ω² (φ · n) at unit modal amplitude (docs/theory.md §0); on a screen
        // n is the face's own normal (opposite on its two sides), elsewhere the surface's.
        if (radiator.open_screen)
          band.data.push_back([&locator, shape, rho, w](const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
            return cplx(rho * w * w * locator.value(*shape, x).dot(n));
          });
        else
          band.data.push_back([&locator, shape, rho, w](const Eigen::Vector3d& x, const Eigen::Vector3d&) {
            return cplx(rho * w * w * locator.normal_component(*shape, x));
          });
        band.vtu_paths.emplace_back();
        if (!options.vtu_dir.empty() &&
            (options.vtu_modes.empty() ||
             std::find(options.vtu_modes.begin(), options.vtu_modes.end(), i) != options.vtu_modes.end())) {
          fs::create_directories(options.vtu_dir);
          char name[40];
          std::snprintf(name, sizeof name, "pressure_mode_%05d.vtu", i);
          band.vtu_paths.back() = (fs::path(options.vtu_dir) / name).string();
        }
        band.structural_wavelength = std::min(band.structural_wavelength, layout.structural_wavelength[size_t(i)]);
      }
    // Each mode is written to the sidecar as soon as its map is done.
    auto finished = [&](size_t slot, const ModeTransfer& solved) {
      const int i = modes[slot];
      ModeTransfer t = solved;
      // Each map carries its own mode's frequency (a group's differ by at most 5e-9).
      t.map.frequency_hz = model.frequency_hz(i);
      t.map.wavenumber = 2 * M_PI * t.map.frequency_hz / options.medium.sound_speed;
      const double w = std::sqrt(model.eigenvalues[i]);
      const double damping = 2 * t.radiated_power / (w * w);  // d_rad = 2W/ω² (docs/theory.md §11.1)
      std::string how;
      if (t.stats.iterations > 0)
        how = fmt::format(", {} GMRES iterations on the {:.1f} Hz factorization", t.stats.iterations, t.factored_at_hz);
      int group_size = 0;
      for (size_t j = 0; j < modes.size(); ++j) group_size += band.omegas[j] == band.omegas[slot] && solve[j];
      if (group_size > 1) how += ", one solve for " + std::to_string(group_size) + " modes";
      // "factors": the bytes of the factorization its solve used (a GMRES mode's is its band's).
      spdlog::info("mode {} ({:.1f} Hz, {} path{}): {} unknowns, {:.1f} s, M = {}, grid {}x{}, fit residual {:.1e}, "
                   "d_rad {:.3e} 1/s, factors {:.2f} GB",
                   i, t.map.frequency_hz, to_string(t.path), how, t.stats.unknowns, t.seconds, t.map.terms(),
                   t.map.theta.size(), t.map.phi.size(), t.map.fit_residual, damping, t.stats.factor_bytes / 1e9);
      write_atomically(sidecar_mode_path(sidecar, i), [&](const std::string& tmp) {
        h5::File f = h5::File::create(tmp);
        f.set_attr("/", "options_key", key);
        f.set_attr("/", "radiation_damping", damping);
        write_ffat_mode(f, 0, t.map);
      });
      ++report->solved;
      progress.update(report->reused + report->solved);
    };
    transfer_band(radiator, band, options, -1, finished);
  }
  spdlog::info("transfer: reused {} of {} modes", report->reused, mine);
  mpi_barrier();
  if (options.stop_after > 0 && report->reused + report->solved < mine) return;
  if (rank != 0) return;
  FfatMaps maps;
  maps.center = radiator.center;
  maps.bounding_radius = radiator.bounding_radius;
  maps.sound_speed = options.medium.sound_speed;
  maps.air_density = options.medium.air_density;
  maps.source_modes_sha256 = sha;
  maps.code_version = SHELLSOUND_VERSION;
  maps.provenance["preset"] = options.preset.name;
  maps.provenance["mesh_path"] = to_string(options.mesh_path);
  maps.provenance["solver"] = to_string(options.solver);
  maps.provenance["pml_profile"] = to_string(options.preset.pml_profile);
  maps.provenance["mpi_ranks"] = std::to_string(size);
  if (use_surrogate) maps.provenance["open_shell_surrogate_thickness"] = std::to_string(surrogate_t);
  else if (!model.closed) maps.provenance["open_shell"] = "two-sided screen";
  for (int i = 0; i < r; ++i) {
    FfatModeMap map;
    double damping = 0;
    if (read_sidecar_mode(sidecar_mode_path(sidecar, i), key, &map, &damping)) {
      maps.modes.push_back(std::move(map));
      maps.radiation_damping.push_back(damping);
    } else if (options.only_modes.empty()) {
      throw NumericalError("transfer: mode " + std::to_string(i) + " is missing from " + sidecar +
                           " after all ranks finished");
    }
  }
  if (int(maps.modes.size()) < r) {  // --modes: the others are still to come
    spdlog::info("transfer: the chosen modes are done; {} of {} modes are in {} (rerun without --modes to finish and "
                 "write {})",
                 maps.modes.size(), r, sidecar, out_path);
    return;
  }
  write_ffat_file(maps, out_path);
  fs::remove_all(sidecar);
  report->complete = true;
  spdlog::info("transfer: wrote {} ({} modes, {:.1f} MB on disk, {:.1f} MB of maps in memory)", out_path, r,
               double(fs::file_size(out_path)) / 1e6, ffat_bytes(maps) / 1e6);
}

}  // namespace shellsound::acoustics
