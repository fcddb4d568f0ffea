// The PML Helmholtz solver of helmholtz_pml.h, in the manner of deal.II's step-29/step-62:
// make grid, set up, assemble, factorize, solve, evaluate.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "common/mpi_session.h"
#include "acoustics/acoustic_domain_mesh.h"
#include "acoustics/helmholtz_pml.h"
#include "common/error.h"
#include "common/log.h"

namespace shellsound::acoustics {

using namespace dealii;
using cplx = std::complex<double>;

const char* to_string(PmlProfile profile) { return profile == PmlProfile::bermudez ? "bermudez" : "polynomial"; }

namespace {

constexpr types::boundary_id kBodyBoundary = 1;
constexpr types::boundary_id kOuterBoundary = 2;

Point<3> to_point(const Eigen::Vector3d& x) { return Point<3>(x[0], x[1], x[2]); }
Eigen::Vector3d to_eigen(const Point<3>& p) { return {p[0], p[1], p[2]}; }

// τ(r) = σ(r)/c (1/m) and its integral from R_0, so that, with k = ω/c,
//   d = 1 + iτ/k,   r̃ = r + (i/k) ∫_{R_0}^r τ   (docs/theory.md §3.1, §3.3).
struct PmlStretch {
  cplx d, s_bar;
};

PmlStretch pml_stretch(const PmlSpec& pml, double r, double k) {
  if (r <= pml.inner_radius) return {1.0, 1.0};
  const double L = pml.outer_radius - pml.inner_radius;
  double tau, tau_integral;
  if (pml.profile == PmlProfile::bermudez) {
    // σ = c/(R_ext − r): τ = 1/(R_ext − r), ∫τ = ln(L/(R_ext − r)). Gauss points never reach R_ext.
    const double gap = std::max(pml.outer_radius - r, 1e-12 * L);
    tau = 1.0 / gap;
    tau_integral = std::log(L / gap);
  } else {
    const int p = pml.polynomial_degree;
    const double tau_max = -(p + 1) * std::log(pml.reflection) / (2 * L);
    const double x = std::min((r - pml.inner_radius) / L, 1.0);
    tau = tau_max * std::pow(x, p);
    tau_integral = tau_max * L * std::pow(x, p + 1) / (p + 1);
  }
  const cplx i(0, 1);
  return {1.0 + i * tau / k, (r + i * tau_integral / k) / r};
}

// Cube-sphere directions: the lattice points of the cube surface [-s, s]^3 mapped to the unit
// sphere equiangularly (tan), so cells are of nearly equal size.
struct CubeSphere {
  std::vector<Eigen::Vector3d> directions;
  std::vector<std::array<int, 4>> quads;  // lexicographic corners (i,j),(i+1,j),(i,j+1),(i+1,j+1)
};

CubeSphere make_cube_sphere(int s) {
  CubeSphere cs;
  std::map<std::array<int, 3>, int> index;
  // Lattice points l ∈ {0..s}^3 on the cube's surface; ξ = 2l/s − 1 ∈ [−1, 1], direction ∝ tan(πξ/4).
  auto vertex = [&](std::array<int, 3> lattice) {
    auto [it, inserted] = index.emplace(lattice, int(cs.directions.size()));
    if (inserted) {
      Eigen::Vector3d d;
      for (int c = 0; c < 3; ++c) d[c] = std::tan(M_PI / 4 * (2.0 * lattice[c] / s - 1.0));
      cs.directions.push_back(d.normalized());
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, s}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = 0; i < s; ++i)
        for (int j = 0; j < s; ++j) {
          std::array<int, 4> q;
          for (int c = 0; c < 4; ++c) {
            std::array<int, 3> l;
            l[axis] = side;
            // Swap the in-face axes on one side so every quad has the same orientation with
            // respect to the outward normal.
            const int da = c & 1, db = c >> 1;
            l[a] = i + (side > 0 ? da : db);
            l[b] = j + (side > 0 ? db : da);
            q[c] = vertex(l);
          }
          cs.quads.push_back(q);
        }
    }
  return cs;
}

class DealiiHelmholtz final : public HelmholtzPmlSolver {
 public:
  DealiiHelmholtz(const Eigen::Vector3d& center, const PmlSpec& pml, LinearSolverKind solver)
      : center_(to_point(center)), pml_(pml), solver_kind_(solver) {}

  void make_shells_grid(const ShellsMeshSpec& spec) {
    const CubeSphere cs = make_cube_sphere(spec.cells_per_cube_edge);
    const int nd = int(cs.directions.size());
    std::vector<Point<3>> vertices;
    for (double r : spec.layer_radii)
      for (const auto& d : cs.directions) vertices.push_back(center_ + to_point(r * d));
    std::vector<CellData<3>> cells;
    for (size_t l = 0; l + 1 < spec.layer_radii.size(); ++l)
      for (const auto& q : cs.quads) {
        CellData<3> cell;
        for (int c = 0; c < 4; ++c) {
          cell.vertices[c] = unsigned(l * nd + q[c]);
          cell.vertices[c + 4] = unsigned((l + 1) * nd + q[c]);
        }
        cells.push_back(cell);
      }
    GridTools::invert_all_negative_measure_cells(vertices, cells);
    GridTools::consistently_order_cells(cells);
    tria_.create_triangulation(vertices, cells, SubCellData());
    tria_.set_all_manifold_ids(0);
    tria_.set_manifold(0, SphericalManifold<3>(center_));
    fe_ = std::make_unique<FE_Q<3>>(spec.fe_degree);
    mapping_ = std::make_unique<MappingQ<3>>(spec.fe_degree);
    quadrature_ = QGauss<3>(spec.fe_degree + 1);
    face_quadrature_ = QGauss<2>(spec.fe_degree + 1);
    set_boundary_ids(spec.body_radius);
  }

  void make_tet_grid(const TetDomainMesh& mesh, int fe_degree) {
    std::vector<Point<3>> vertices;
    for (int v = 0; v < mesh.vertices.rows(); ++v)
      vertices.emplace_back(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
    std::vector<CellData<3>> cells(size_t(mesh.tetrahedra.rows()), CellData<3>(4));
    for (int t = 0; t < mesh.tetrahedra.rows(); ++t)
      for (int c = 0; c < 4; ++c) cells[t].vertices[c] = unsigned(mesh.tetrahedra(t, c));
    tria_.create_triangulation(vertices, cells, SubCellData());
    fe_ = std::make_unique<FE_SimplexP<3>>(fe_degree);
    mapping_ = std::make_unique<MappingFE<3>>(FE_SimplexP<3>(1));
    quadrature_ = QGaussSimplex<3>(fe_degree + 1);
    face_quadrature_ = QGaussSimplex<2>(fe_degree + 1);
    double body_radius = 0;
    for (int t = 0; t < mesh.boundary_triangles.rows(); ++t)
      if (mesh.boundary_tag[t] == 1)
        for (int c = 0; c < 3; ++c)
          body_radius = std::max(body_radius, (mesh.vertices.row(mesh.boundary_triangles(t, c)).transpose() -
                                               to_eigen(center_)).norm());
    set_boundary_ids(body_radius);
  }

  // Boundary faces on the outer sphere get kOuterBoundary, all others (the body) kBodyBoundary.
  void set_boundary_ids(double body_radius) {
    const double split = 0.5 * (body_radius + pml_.outer_radius);
    for (const auto& cell : tria_.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          cell->face(f)->set_boundary_id((cell->face(f)->center() - center_).norm() > split ? kOuterBoundary
                                                                                              : kBodyBoundary);
  }

  void setup_system() {
    const double t0 = wall_seconds();
    dof_handler_.reinit(tria_);
    dof_handler_.distribute_dofs(*fe_);
    DoFRenumbering::Cuthill_McKee(dof_handler_);
    DynamicSparsityPattern dsp(dof_handler_.n_dofs());
    DoFTools::make_sparsity_pattern(dof_handler_, dsp);
    sparsity_.copy_from(dsp);
    matrix_.reinit(sparsity_);
    stats_.unknowns = (long long)dof_handler_.n_dofs();
    stats_.cells = (long long)tria_.n_active_cells();
    cache_ = std::make_unique<GridTools::Cache<3>>(tria_, *mapping_);
    stats_.setup_seconds = wall_seconds() - t0;
  }

  long long unknowns() const override { return stats_.unknowns; }
  const HelmholtzStats& stats() const override { return stats_; }

  double estimate_factor_bytes() override {
    if (solver_kind_ == LinearSolverKind::zmumps) {
      analyze_pattern();
      return zmumps_.estimated_factor_bytes();
    }
    // UMFPACK has no cheap a-priori estimate: a rough fill model, n^{4/3} growth for 3-D meshes
    // with an assumed (not fitted) constant, 16 bytes per complex entry. Only the memory refusal
    // uses it.
    const double n = double(stats_.unknowns);
    return 16.0 * 60.0 * std::pow(n, 4.0 / 3.0) * std::pow(fe_->degree, 1.0);
  }

  // The symmetric pattern's upper triangle, in the order factorize() passes values.
  void analyze_pattern() {
    if (zmumps_.analyzed()) return;
    std::vector<int> rows, cols;
    for (unsigned i = 0; i < sparsity_.n_rows(); ++i)
      for (auto it = sparsity_.begin(i); it != sparsity_.end(i); ++it)
        if (it->column() >= i) {
          rows.push_back(int(i));
          cols.push_back(int(it->column()));
        }
    zmumps_.analyze(int(sparsity_.n_rows()), std::move(rows), std::move(cols));
  }

  // a(p, v) = ∫ (A ∇p)·∇v − k² J p v   (docs/theory.md §3.2). Outside the PML, A = I and J = 1, so
  // the air's part is K − k² M with K, M real and independent of k: they are assembled once per
  // mesh (assemble_air), and each wavenumber only adds the cells that reach into the PML, where
  // A and J depend on k through d = 1 + iτ/k and s̄.
  void assemble(double k) {
    if (!air_assembled_) assemble_air();
    const double t0 = wall_seconds();
    const double k2 = k * k;
    size_t e = 0;
    for (unsigned row = 0; row < matrix_.m(); ++row)
      for (auto a = matrix_.begin(row); a != matrix_.end(row); ++a, ++e)
        a->value() = air_stiffness_[e] - k2 * air_mass_[e];
    for_each_pml_cell_matrix(k, [&](size_t, const std::vector<types::global_dof_index>& dofs,
                                    const FullMatrix<cplx>& cell_matrix) {
      for (unsigned i = 0; i < dofs.size(); ++i)
        for (unsigned j = 0; j < dofs.size(); ++j) matrix_.add(dofs[i], dofs[j], cell_matrix(i, j));
    });
    stats_.assemble_seconds = wall_seconds() - t0 + air_assemble_seconds_;
    air_assemble_seconds_ = 0;  // counted once, with the first wavenumber
  }

  // The element matrices of the cells in the PML at wavenumber k, handed to add(c, dofs, matrix)
  // for the c-th of pml_cells_.
  template <class Add>
  void for_each_pml_cell_matrix(double k, Add add) const {
    const double k2 = k * k;
    FEValues<3> fe_values(*mapping_, *fe_, quadrature_,
                          update_values | update_gradients | update_quadrature_points | update_JxW_values);
    const unsigned n = fe_->n_dofs_per_cell();
    FullMatrix<cplx> cell_matrix(n, n);
    std::vector<types::global_dof_index> dofs(n);
    for (size_t c = 0; c < pml_cells_.size(); ++c) {
      const auto& cell = pml_cells_[c];
      fe_values.reinit(cell);
      cell_matrix = cplx(0);
      for (const unsigned q : fe_values.quadrature_point_indices()) {
        const Tensor<1, 3> x = fe_values.quadrature_point(q) - center_;
        const double r = x.norm();
        const Tensor<1, 3> r_hat = x / r;
        const PmlStretch st = pml_stretch(pml_, r, k);
        const cplx a_radial = st.s_bar * st.s_bar / st.d, a_tangential = st.d;
        const cplx mass = k2 * st.d * st.s_bar * st.s_bar;
        const double jxw = fe_values.JxW(q);
        for (unsigned i = 0; i < n; ++i) {
          const Tensor<1, 3> gi = fe_values.shape_grad(i, q);
          const double gi_r = gi * r_hat;
          const double vi = fe_values.shape_value(i, q);
          for (unsigned j = 0; j <= i; ++j) {
            const Tensor<1, 3> gj = fe_values.shape_grad(j, q);
            const double gj_r = gj * r_hat;
            // (A∇φ_j)·∇φ_i = a_r (∂_r φ_j)(∂_r φ_i) + a_t (∇φ_j·∇φ_i − ∂_r φ_j ∂_r φ_i)
            const cplx stiffness = a_radial * (gi_r * gj_r) + a_tangential * (gi * gj - gi_r * gj_r);
            cell_matrix(i, j) += (stiffness - mass * vi * fe_values.shape_value(j, q)) * jxw;
          }
        }
      }
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < i; ++j) cell_matrix(j, i) = cell_matrix(i, j);
      cell->get_dof_indices(dofs);
      add(c, dofs, cell_matrix);
    }
  }

  // P(k): the PML cells' part of A(k) on the entries they touch (pml_rows_, pml_cols_).
  std::vector<cplx> pml_part(double k) {
    if (!air_assembled_) assemble_air();
    const unsigned n = fe_->n_dofs_per_cell();
    if (pml_entry_of_cell_.empty() && !pml_cells_.empty()) {  // the entry table, once per mesh
      std::vector<int> compact(sparsity_.n_nonzero_elements(), -1);
      pml_entry_of_cell_.resize(pml_cells_.size() * n * n);
      std::vector<types::global_dof_index> dofs(n);
      for (size_t c = 0; c < pml_cells_.size(); ++c) {
        pml_cells_[c]->get_dof_indices(dofs);
        for (unsigned i = 0; i < n; ++i)
          for (unsigned j = 0; j < n; ++j) {
            int& slot = compact[sparsity_(dofs[i], dofs[j])];
            if (slot < 0) {
              slot = int(pml_rows_.size());
              pml_rows_.push_back(unsigned(dofs[i]));
              pml_cols_.push_back(unsigned(dofs[j]));
            }
            pml_entry_of_cell_[(c * n + i) * n + j] = slot;
          }
      }
    }
    std::vector<cplx> values(pml_rows_.size(), cplx(0));
    for_each_pml_cell_matrix(k, [&](size_t c, const std::vector<types::global_dof_index>&,
                                    const FullMatrix<cplx>& cell_matrix) {
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < n; ++j) values[size_t(pml_entry_of_cell_[(c * n + i) * n + j])] += cell_matrix(i, j);
    });
    return values;
  }

  // w = A(k) z = K z − k² M z + P(k) z, P(k) from pml_part(k).
  void apply_matrix(double k, const std::vector<cplx>& pml, const Vector<cplx>& z, Vector<cplx>& w) const {
    const double k2 = k * k;
    size_t e = 0;
    for (unsigned row = 0; row < sparsity_.n_rows(); ++row) {
      cplx sum = 0;
      for (auto it = sparsity_.begin(row); it != sparsity_.end(row); ++it, ++e)
        sum += (air_stiffness_[e] - k2 * air_mass_[e]) * z[it->column()];
      w[row] = sum;
    }
    for (size_t p = 0; p < pml.size(); ++p) w[pml_rows_[p]] += pml[p] * z[pml_cols_[p]];
  }

  // K_ij = ∫ ∇φ_j·∇φ_i and M_ij = ∫ φ_j φ_i over the cells whose quadrature points all lie
  // outside the PML (r ≤ R_0, where the stretch is the identity); the other cells are kept in
  // pml_cells_ for assemble(k).
  void assemble_air() {
    const double t0 = wall_seconds();
    SparseMatrix<double> air_stiffness(sparsity_), air_mass(sparsity_);
    pml_cells_.clear();
    FEValues<3> fe_values(*mapping_, *fe_, quadrature_,
                          update_values | update_gradients | update_quadrature_points | update_JxW_values);
    const unsigned n = fe_->n_dofs_per_cell();
    FullMatrix<double> cell_stiffness(n, n), cell_mass(n, n);
    std::vector<types::global_dof_index> dofs(n);
    for (const auto& cell : dof_handler_.active_cell_iterators()) {
      fe_values.reinit(cell);
      bool in_pml = false;
      for (const unsigned q : fe_values.quadrature_point_indices())
        in_pml = in_pml || (fe_values.quadrature_point(q) - center_).norm() > pml_.inner_radius;
      if (in_pml) {
        pml_cells_.push_back(cell);
        continue;
      }
      cell_stiffness = 0;
      cell_mass = 0;
      for (const unsigned q : fe_values.quadrature_point_indices()) {
        const double jxw = fe_values.JxW(q);
        for (unsigned i = 0; i < n; ++i)
          for (unsigned j = 0; j <= i; ++j) {
            cell_stiffness(i, j) += (fe_values.shape_grad(i, q) * fe_values.shape_grad(j, q)) * jxw;
            cell_mass(i, j) += fe_values.shape_value(i, q) * fe_values.shape_value(j, q) * jxw;
          }
      }
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < i; ++j) cell_stiffness(j, i) = cell_stiffness(i, j), cell_mass(j, i) = cell_mass(i, j);
      cell->get_dof_indices(dofs);
      air_stiffness.add(dofs, cell_stiffness);
      air_mass.add(dofs, cell_mass);
    }
    air_stiffness_.clear();
    air_mass_.clear();
    air_stiffness_.reserve(sparsity_.n_nonzero_elements());
    air_mass_.reserve(sparsity_.n_nonzero_elements());
    for (unsigned row = 0; row < sparsity_.n_rows(); ++row)
      for (auto s = air_stiffness.begin(row), m = air_mass.begin(row); s != air_stiffness.end(row); ++s, ++m) {
        air_stiffness_.push_back(s->value());
        air_mass_.push_back(m->value());
      }
    air_assembled_ = true;
    air_assemble_seconds_ = wall_seconds() - t0;
    spdlog::debug("Helmholtz assembly: K and M of {} air cells once, {} PML cells per wavenumber ({:.2f} s)",
                  tria_.n_active_cells() - pml_cells_.size(), pml_cells_.size(), air_assemble_seconds_);
  }

  void factorize(double k, double sound_speed) override {
    assemble(k);
    const double t0 = wall_seconds();
    if (solver_kind_ == LinearSolverKind::zmumps) {
      analyze_pattern();
      std::vector<cplx> values;
      values.reserve(sparsity_.n_nonzero_elements() / 2 + sparsity_.n_rows());
      for (unsigned i = 0; i < matrix_.m(); ++i)
        for (auto it = matrix_.begin(i); it != matrix_.end(i); ++it)
          if (it->column() >= i) values.push_back(it->value());
      zmumps_.factorize(values);
      stats_.factor_bytes = zmumps_.factor_bytes();
    } else {
      umfpack_ = std::make_unique<SparseDirectUMFPACK>();
      umfpack_->factorize(matrix_);
      stats_.factor_bytes = 0;
    }
    stats_.factor_seconds = wall_seconds() - t0;
  }

  // b_i = ∮_body ∂p/∂n_out φ_i dS = −∮_body g φ_i dS, g = ∂p/∂n_body.
  Vector<cplx> assemble_rhs(const NeumannData& g) const {
    Vector<cplx> rhs(dof_handler_.n_dofs());
    FEFaceValues<3> fv(*mapping_, *fe_, face_quadrature_,
                       update_values | update_quadrature_points | update_normal_vectors | update_JxW_values);
    const unsigned n = fe_->n_dofs_per_cell();
    std::vector<types::global_dof_index> dofs(n);
    for (const auto& cell : dof_handler_.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kBodyBoundary) {
          fv.reinit(cell, f);
          cell->get_dof_indices(dofs);
          for (const unsigned q : fv.quadrature_point_indices()) {
            const Tensor<1, 3> n_out = fv.normal_vector(q);  // out of the air = into the body
            const cplx gq = g(to_eigen(fv.quadrature_point(q)), Eigen::Vector3d(-n_out[0], -n_out[1], -n_out[2]));
            for (unsigned i = 0; i < n; ++i) rhs(dofs[i]) -= gq * fv.shape_value(i, q) * fv.JxW(q);
          }
        }
    return rhs;
  }

  // v_i ← A(k0)⁻¹ v_i with the current factors, for every vector of the block in one solve.
  void apply_factors(std::vector<Vector<cplx>*> block) {
    if (block.empty()) return;
    if (solver_kind_ == LinearSolverKind::zmumps) {
      const size_t n = block.front()->size();
      std::vector<cplx> columns(n * block.size());
      for (size_t c = 0; c < block.size(); ++c) std::copy(block[c]->begin(), block[c]->end(), columns.begin() + c * n);
      zmumps_.solve(columns, int(block.size()));
      for (size_t c = 0; c < block.size(); ++c)
        std::copy(columns.begin() + c * n, columns.begin() + (c + 1) * n, block[c]->begin());
    } else {
      for (Vector<cplx>* v : block) umfpack_->solve(*v);
    }
  }

  // One datum's right-preconditioned GMRES from x = 0 (no restart): Arnoldi on A P⁻¹ with
  // modified Gram–Schmidt, complex Givens rotations on the Hessenberg matrix, x = P⁻¹ V y at the
  // end (P: the factors). Its steps are taken in lockstep with the other data's (solve_near).
  struct Krylov {
    double k = 0;
    std::vector<cplx> pml;  // P(k)
    Vector<cplx> b;
    double beta = 0;
    std::vector<Vector<cplx>> basis;
    std::vector<std::vector<cplx>> h;  // h[j][i]: column j of the Hessenberg matrix
    std::vector<double> cs;
    std::vector<cplx> sn, g;
    int iterations = 0;  // > 0: converged in this many; −1: not within max_iterations
    double residual = 1;  // relative residual estimate, |g_{j+1}| / β
    bool running() const { return iterations == 0; }
  };

  // Arnoldi step j of system s on w = A(k) P⁻¹ v_j; marks it converged at the tolerance.
  void arnoldi_step(Krylov& s, int j, Vector<cplx>& w, double tolerance) const {
    auto dot = [](const Vector<cplx>& u, const Vector<cplx>& v) {  // u^H v
      cplx sum = 0;
      for (size_t i = 0; i < u.size(); ++i) sum += std::conj(u[i]) * v[i];
      return sum;
    };
    const size_t jj = size_t(j);
    s.h.emplace_back(jj + 2, cplx(0));
    auto& col = s.h.back();
    for (size_t i = 0; i <= jj; ++i) {
      col[i] = dot(s.basis[i], w);
      w.add(-col[i], s.basis[i]);
    }
    const double norm = w.l2_norm();
    col[jj + 1] = norm;
    for (size_t i = 0; i < jj; ++i) {  // the earlier rotations, then a new one that zeroes h(j+1, j)
      const cplx a = col[i], c = col[i + 1];
      col[i] = s.cs[i] * a + s.sn[i] * c;
      col[i + 1] = -std::conj(s.sn[i]) * a + s.cs[i] * c;
    }
    const cplx a = col[jj];
    const double nu = std::hypot(std::abs(a), norm);
    s.cs.push_back(std::abs(a) / nu);
    s.sn.push_back(std::abs(a) > 0 ? (a / std::abs(a)) * norm / nu : cplx(1));
    col[jj] = std::abs(a) > 0 ? a / std::abs(a) * nu : cplx(norm);
    col[jj + 1] = 0;
    s.g.push_back(-std::conj(s.sn[jj]) * s.g[jj]);
    s.g[jj] = s.cs[jj] * s.g[jj];
    if (!std::isfinite(std::abs(s.g[jj + 1])))
      throw NumericalError("GMRES on the Helmholtz matrix produced non-finite values");
    s.residual = std::abs(s.g[jj + 1]) / s.beta;
    if (std::abs(s.g[jj + 1]) <= tolerance * s.beta || norm == 0) {
      s.iterations = j + 1;
      return;
    }
    s.basis.emplace_back(w);
    s.basis.back() /= cplx(norm);
  }

  // y from the triangular system, then x = V y (P⁻¹ is applied by the caller).
  static Vector<cplx> krylov_combination(const Krylov& s) {
    const int done = s.iterations;
    std::vector<cplx> y(static_cast<size_t>(done));
    for (int i = done - 1; i >= 0; --i) {
      cplx sum = s.g[size_t(i)];
      for (int l = i + 1; l < done; ++l) sum -= s.h[size_t(l)][size_t(i)] * y[size_t(l)];
      y[size_t(i)] = sum / s.h[size_t(i)][size_t(i)];
    }
    Vector<cplx> x(s.b.size());
    for (int i = 0; i < done; ++i) x.add(y[size_t(i)], s.basis[size_t(i)]);
    return x;
  }

  double solve_near_bytes_per_datum(int max_iterations) const override {
    const double n = double(dof_handler_.n_dofs()), entry = sizeof(cplx);
    // Before the first pml_part the PML's entries are not counted yet: at most a third of all.
    const double pml_entries =
        pml_rows_.empty() ? double(sparsity_.n_nonzero_elements()) / 3 : double(pml_rows_.size());
    return (max_iterations + 4) * n * entry + pml_entries * entry;
  }

  std::vector<int> solve_near(const std::vector<double>& ks, const std::vector<NeumannData>& data, double tolerance,
                              int max_iterations) override {
    if (ks.size() != data.size()) throw std::invalid_argument("solve_near: ks and data differ in length");
    const double t_assemble = wall_seconds();
    const size_t count = data.size(), n = dof_handler_.n_dofs();
    std::vector<Krylov> systems(count);
    for (size_t d = 0; d < count; ++d) {
      Krylov& s = systems[d];
      s.k = ks[d];
      s.pml = d > 0 && ks[d] == ks[d - 1] ? systems[d - 1].pml : pml_part(ks[d]);
      s.b = assemble_rhs(data[d]);
      s.beta = s.b.l2_norm();
      s.g.push_back(s.beta);
      if (s.beta == 0) {
        s.iterations = 1;  // x = 0
        s.g = {0};
        s.h = {{cplx(1), cplx(0)}};
        s.basis.emplace_back(n);
        continue;
      }
      s.basis.push_back(s.b);
      s.basis.back() /= cplx(s.beta);
    }
    stats_.assemble_seconds = wall_seconds() - t_assemble;
    const double t0 = wall_seconds();
    std::vector<Vector<cplx>> z(count, Vector<cplx>(n));
    Vector<cplx> w(n);
    for (int j = 0; j < max_iterations; ++j) {
      std::vector<Vector<cplx>*> block;
      std::vector<size_t> running;
      for (size_t d = 0; d < count; ++d)
        if (systems[d].running()) {
          z[d] = systems[d].basis[size_t(j)];
          block.push_back(&z[d]);
          running.push_back(d);
        }
      if (running.empty()) break;
      apply_factors(block);
      for (const size_t d : running) {
        apply_matrix(systems[d].k, systems[d].pml, z[d], w);
        arnoldi_step(systems[d], j, w, tolerance);
      }
    }
    // x = P⁻¹ V y for the converged data, in one solve.
    std::vector<int> iterations(count);
    std::vector<Vector<cplx>> solutions(count);
    std::vector<Vector<cplx>*> block;
    stats_.max_relative_residual = 0;
    int worst = 0;
    for (size_t d = 0; d < count; ++d) {
      Krylov& s = systems[d];
      if (s.running()) s.iterations = -1;
      iterations[d] = s.iterations;
      if (s.iterations < 0) {
        stats_.max_relative_residual = std::max(stats_.max_relative_residual, s.residual);  // where GMRES stopped
        continue;
      }
      solutions[d] = krylov_combination(s);
      s.basis.clear();
      if (s.beta > 0) block.push_back(&solutions[d]);
      worst = std::max(worst, s.iterations);
    }
    apply_factors(block);
    // Every solution is checked against its own A(k): the recurrence's estimate may drift from
    // ||A x − b||; such a datum counts as not converged.
    for (size_t d = 0; d < count; ++d) {
      if (iterations[d] < 0) continue;
      apply_matrix(systems[d].k, systems[d].pml, solutions[d], w);
      w -= systems[d].b;
      const double rel = systems[d].beta > 0 ? w.l2_norm() / systems[d].beta : w.l2_norm();
      if (!std::isfinite(rel) || !std::isfinite(solutions[d].l2_norm()))
        throw NumericalError("GMRES on the Helmholtz matrix produced non-finite values");
      if (rel > 10 * tolerance) {
        iterations[d] = -1;
        solutions[d] = Vector<cplx>();
      }
      stats_.max_relative_residual = std::max(stats_.max_relative_residual, rel);
    }
    data_ = data;
    solutions_ = std::move(solutions);
    stats_.iterations = worst;
    stats_.solve_seconds = wall_seconds() - t0;
    return iterations;
  }

  void solve(const std::vector<NeumannData>& data) override {
    const double t0 = wall_seconds();
    const size_t n = dof_handler_.n_dofs();
    data_ = data;
    solutions_.assign(data.size(), Vector<cplx>());
    std::vector<Vector<cplx>> rhs(data.size());
    for (size_t m = 0; m < data.size(); ++m) rhs[m] = assemble_rhs(data[m]);
    if (solver_kind_ == LinearSolverKind::zmumps) {
      std::vector<cplx> block(n * data.size());
      for (size_t m = 0; m < data.size(); ++m) std::copy(rhs[m].begin(), rhs[m].end(), block.begin() + m * n);
      zmumps_.solve(block, int(data.size()));
      for (size_t m = 0; m < data.size(); ++m) {
        solutions_[m].reinit(n);
        std::copy(block.begin() + m * n, block.begin() + (m + 1) * n, solutions_[m].begin());
      }
    } else {
      for (size_t m = 0; m < data.size(); ++m) {
        solutions_[m] = rhs[m];
        umfpack_->solve(solutions_[m]);
      }
    }
    check_residuals(rhs);
    if (stats_.max_relative_residual > 1e-6) {
      std::ostringstream s;
      s << "Helmholtz solve residual " << stats_.max_relative_residual
        << " exceeds 1e-6: the factorization is not accurate (matrix near singular)";
      throw NumericalError(s.str());
    }
    stats_.iterations = 0;
    stats_.solve_seconds = wall_seconds() - t0;
  }

  // Every solve is checked: a failed factorization must be an error, never NaN maps.
  void check_residuals(const std::vector<Vector<cplx>>& rhs) {
    const size_t n = dof_handler_.n_dofs();
    stats_.max_relative_residual = 0;
    for (size_t m = 0; m < rhs.size(); ++m) {
      Vector<cplx> residual(n);
      matrix_.vmult(residual, solutions_[m]);
      residual -= rhs[m];
      const double b = rhs[m].l2_norm();
      const double rel = b > 0 ? residual.l2_norm() / b : residual.l2_norm();
      if (!std::isfinite(rel) || !std::isfinite(solutions_[m].l2_norm()))
        throw NumericalError("Helmholtz solve produced non-finite values (factorization failed)");
      stats_.max_relative_residual = std::max(stats_.max_relative_residual, rel);
    }
  }

  std::vector<cplx> pressure(int index, const std::vector<Eigen::Vector3d>& points) const override {
    std::vector<Point<3>> pts;
    pts.reserve(points.size());
    for (const auto& x : points) pts.push_back(to_point(x));
    const auto [cells, unit_points, maps] = GridTools::compute_point_locations(*cache_, pts);
    std::vector<cplx> values(points.size(), cplx(NAN, NAN));
    const Vector<cplx>& u = solutions_.at(size_t(index));
    std::vector<types::global_dof_index> dofs(fe_->n_dofs_per_cell());
    size_t found = 0;
    for (size_t c = 0; c < cells.size(); ++c) {
      // compute_point_locations returns triangulation cells: their DoFs through the DoF handler's.
      const typename DoFHandler<3>::active_cell_iterator cell(&tria_, cells[c]->level(), cells[c]->index(),
                                                             &dof_handler_);
      cell->get_dof_indices(dofs);
      // p(x) = Σ_i u_i φ̂_i(x̂): Lagrange shape values at the reference point need no mapping.
      for (size_t q = 0; q < unit_points[c].size(); ++q) {
        cplx v = 0;
        for (unsigned i = 0; i < dofs.size(); ++i) v += u[dofs[i]] * fe_->shape_value(i, unit_points[c][q]);
        values[maps[c][q]] = v;
      }
      found += unit_points[c].size();
    }
    if (found != points.size())
      throw NumericalError("pressure requested at " + std::to_string(points.size() - found) +
                           " points outside the acoustic domain");
    return values;
  }

  double radiated_power(int index, double omega, double air_density) const override {
    FEFaceValues<3> fv(*mapping_, *fe_, face_quadrature_,
                       update_values | update_quadrature_points | update_normal_vectors | update_JxW_values);
    std::vector<cplx> p(face_quadrature_.size());
    const cplx i(0, 1);
    double power = 0;
    for (const auto& cell : dof_handler_.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kBodyBoundary) {
          fv.reinit(cell, f);
          fv.get_function_values(solutions_.at(size_t(index)), p);
          for (const unsigned q : fv.quadrature_point_indices()) {
            const Tensor<1, 3> n_out = fv.normal_vector(q);
            const cplx g = data_[size_t(index)](to_eigen(fv.quadrature_point(q)),
                                                Eigen::Vector3d(-n_out[0], -n_out[1], -n_out[2]));
            const cplx v_n = -i * g / (air_density * omega);
            power += 0.5 * std::real(p[q] * std::conj(v_n)) * fv.JxW(q);
          }
        }
    return power;
  }

  void write_vtu(int index, const std::string& path) const override {
    const Vector<cplx>& u = solutions_.at(size_t(index));
    Vector<double> re(u.size()), im(u.size()), magnitude(u.size());
    for (size_t i = 0; i < u.size(); ++i) {
      re[i] = u[i].real();
      im[i] = u[i].imag();
      magnitude[i] = std::abs(u[i]);
    }
    DataOut<3> out;
    out.attach_dof_handler(dof_handler_);
    out.add_data_vector(magnitude, "abs_p");
    out.add_data_vector(re, "re_p");
    out.add_data_vector(im, "im_p");
    out.build_patches(*mapping_, fe_->degree, DataOut<3>::curved_inner_cells);
    std::ofstream file(path);
    if (!file) throw InputError(path + ": cannot write the VTU file", "choose a writable --vtu directory");
    out.write_vtu(file);
  }

 private:
  Point<3> center_;
  PmlSpec pml_;
  LinearSolverKind solver_kind_;
  Triangulation<3> tria_;
  std::unique_ptr<FiniteElement<3>> fe_;
  std::unique_ptr<Mapping<3>> mapping_;
  Quadrature<3> quadrature_;
  Quadrature<2> face_quadrature_;
  DoFHandler<3> dof_handler_;
  SparsityPattern sparsity_;
  SparseMatrix<cplx> matrix_;
  // The air's k-independent parts of the matrix (assemble_air), in the sparsity pattern's order
  // of entries, and the cells assembled per k, with the entries they touch (pml_part).
  std::vector<double> air_stiffness_, air_mass_;
  std::vector<DoFHandler<3>::active_cell_iterator> pml_cells_;
  std::vector<unsigned> pml_rows_, pml_cols_;
  std::vector<int> pml_entry_of_cell_;  // (cell, i, j) -> index into pml_rows_/pml_cols_
  bool air_assembled_ = false;
  double air_assemble_seconds_ = 0;
  std::unique_ptr<GridTools::Cache<3>> cache_;
  ZmumpsSymmetricSolver zmumps_;
  std::unique_ptr<SparseDirectUMFPACK> umfpack_;
  std::vector<NeumannData> data_;
  std::vector<Vector<cplx>> solutions_;
  HelmholtzStats stats_;
};

void check_pml(const PmlSpec& pml, double body_radius) {
  if (!(pml.inner_radius > body_radius))
    throw InputError("PML inner radius " + std::to_string(pml.inner_radius) + " m is inside the body (radius " +
                         std::to_string(body_radius) + " m)",
                     "start the PML outside the object's bounding sphere");
  if (!(pml.outer_radius > pml.inner_radius))
    throw InputError("PML outer radius must exceed its inner radius", "give a PML of positive thickness");
}

}  // namespace

std::unique_ptr<HelmholtzPmlSolver> HelmholtzPmlSolver::on_concentric_shells(const ShellsMeshSpec& spec,
                                                                            LinearSolverKind solver) {
  ensure_mpi();  // deal.II and ZMUMPS are the MPI builds
  check_pml(spec.pml, spec.body_radius);
  if (spec.layer_radii.size() < 2 || std::abs(spec.layer_radii.front() - spec.body_radius) > 1e-12 * spec.body_radius ||
      std::abs(spec.layer_radii.back() - spec.pml.outer_radius) > 1e-12 * spec.body_radius)
    throw InputError("shell layer radii must run from the body radius to the PML's outer radius",
                     "fix the concentric-shell mesh specification");
  for (size_t i = 1; i < spec.layer_radii.size(); ++i)
    if (!(spec.layer_radii[i] > spec.layer_radii[i - 1]))
      throw InputError("shell layer radii must increase", "fix the concentric-shell mesh specification");
  auto s = std::make_unique<DealiiHelmholtz>(spec.center, spec.pml, solver);
  s->make_shells_grid(spec);
  s->setup_system();
  return s;
}

std::unique_ptr<HelmholtzPmlSolver> HelmholtzPmlSolver::on_tetrahedra(const TetDomainMesh& mesh,
                                                                     const Eigen::Vector3d& center,
                                                                     const PmlSpec& pml, int fe_degree,
                                                                     LinearSolverKind solver) {
  ensure_mpi();  // deal.II and ZMUMPS are the MPI builds
  auto s = std::make_unique<DealiiHelmholtz>(center, pml, solver);
  s->make_tet_grid(mesh, fe_degree);
  s->setup_system();
  return s;
}

}  // namespace shellsound::acoustics
