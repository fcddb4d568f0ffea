// Solid modal analysis with deal.II (step-8's linear elasticity on simplices, with a mass matrix).
#include <deal.II/base/quadrature.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/fe_values_extractors.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>

#include <Eigen/Geometry>
#include <numeric>
#include <stdexcept>

#include "common/mpi_session.h"
#include "common/log.h"
#include "modal/solid_modes.h"

namespace shellsound {

namespace {

using namespace dealii;

// Pieces of material: vertices joined through tetrahedra (union-find).
std::vector<int> vertex_pieces(const TetMesh& mesh, int* count) {
  std::vector<int> parent(size_t(mesh.vertices.rows()));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[size_t(v)] != v) v = parent[size_t(v)] = parent[size_t(parent[size_t(v)])];
    return v;
  };
  for (Eigen::Index t = 0; t < mesh.tetrahedra.rows(); ++t)
    for (int i = 1; i < 4; ++i) parent[size_t(find(int(mesh.tetrahedra(t, i))))] = find(int(mesh.tetrahedra(t, 0)));
  std::vector<int> id(parent.size(), -1), piece(parent.size(), -1);
  int n = 0;
  for (Eigen::Index t = 0; t < mesh.tetrahedra.rows(); ++t)
    for (int i = 0; i < 4; ++i) {
      const int v = int(mesh.tetrahedra(t, i)), r = find(v);
      if (id[size_t(r)] < 0) id[size_t(r)] = n++;
      piece[size_t(v)] = id[size_t(r)];
    }
  *count = n;
  return piece;
}

// deal.II's CSR (diagonal first in each row) to Eigen's CSC. The matrices are symmetric, so row i
// of deal.II's matrix is column i of Eigen's.
Eigen::SparseMatrix<double> to_eigen(const SparseMatrix<double>& A) {
  const Eigen::Index n = Eigen::Index(A.m());
  Eigen::SparseMatrix<double> B(n, n);
  B.reserve(Eigen::VectorXi::Constant(n, 0));
  std::vector<std::pair<unsigned, double>> row;
  B.resize(n, n);
  B.reserve(Eigen::Index(A.n_nonzero_elements()));
  for (unsigned i = 0; i < A.m(); ++i) {
    row.clear();
    for (auto it = A.begin(i); it != A.end(i); ++it) row.emplace_back(unsigned(it->column()), it->value());
    std::sort(row.begin(), row.end());
    B.startVec(Eigen::Index(i));
    for (const auto& [j, v] : row) B.insertBack(Eigen::Index(j), Eigen::Index(i)) = v;
  }
  B.finalize();
  return B;
}

}  // namespace

SolidSystem assemble_solid_system(const TetMesh& mesh, const Material& material, int fe_degree) {
  ensure_mpi();  // deal.II is the MPI build
  if (fe_degree < 1 || fe_degree > 3) throw std::invalid_argument("assemble_solid_system: fe_degree must be 1..3");
  if (mesh.tetrahedra.rows() == 0) throw std::invalid_argument("assemble_solid_system: no tetrahedra");
  const double t0 = wall_seconds();
  SolidSystem sys;

  // ---- grid: the tetrahedra as they are (positively oriented), vertex numbering kept ----
  Triangulation<3> tria;
  {
    std::vector<Point<3>> vertices;
    vertices.reserve(size_t(mesh.vertices.rows()));
    for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v)
      vertices.emplace_back(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
    std::vector<CellData<3>> cells(size_t(mesh.tetrahedra.rows()), CellData<3>(4));
    for (Eigen::Index t = 0; t < mesh.tetrahedra.rows(); ++t)
      for (int c = 0; c < 4; ++c) cells[size_t(t)].vertices[unsigned(c)] = unsigned(mesh.tetrahedra(t, c));
    tria.create_triangulation(vertices, cells, SubCellData());
  }

  // ---- the vector-valued P_p space, the flat simplex mapping, and a quadrature exact for the
  // mass integrand (degree 2p): QGaussSimplex(p + 1) integrates degree 2p + 1 exactly ----
  const FESystem<3> fe(FE_SimplexP<3>(unsigned(fe_degree)), 3);
  const MappingFE<3> mapping(FE_SimplexP<3>(1));
  const QGaussSimplex<3> quadrature(unsigned(fe_degree) + 1);
  DoFHandler<3> dof_handler(tria);
  dof_handler.distribute_dofs(fe);
  const unsigned n_dofs = unsigned(dof_handler.n_dofs());
  DynamicSparsityPattern dsp(n_dofs);
  DoFTools::make_sparsity_pattern(dof_handler, dsp);
  SparsityPattern pattern;
  pattern.copy_from(dsp);
  SparseMatrix<double> K(pattern), M(pattern);

  const double E = material.youngs_modulus, nu = material.poisson_ratio, rho = material.density;
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const FEValuesExtractors::Vector displacement(0);
  FEValues<3> fe_values(mapping, fe, quadrature, update_values | update_gradients | update_JxW_values);
  const unsigned n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_K(n, n), cell_M(n, n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<double> div(n);
  std::vector<SymmetricTensor<2, 3>> eps(n);
  std::vector<Tensor<1, 3>> phi(n);
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fe_values.reinit(cell);
    cell_K = 0;
    cell_M = 0;
    for (const unsigned q : fe_values.quadrature_point_indices()) {
      const double jxw = fe_values.JxW(q);
      for (unsigned i = 0; i < n; ++i) {
        div[i] = fe_values[displacement].divergence(i, q);
        eps[i] = fe_values[displacement].symmetric_gradient(i, q);
        phi[i] = fe_values[displacement].value(i, q);
      }
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j <= i; ++j) {
          // σ(φ_j) : ε(φ_i) = λ (∇·φ_j)(∇·φ_i) + 2μ ε(φ_j) : ε(φ_i)
          cell_K(i, j) += (lambda * div[i] * div[j] + 2 * mu * (eps[i] * eps[j])) * jxw;
          cell_M(i, j) += rho * (phi[i] * phi[j]) * jxw;
        }
    }
    for (unsigned i = 0; i < n; ++i)
      for (unsigned j = 0; j < i; ++j) {
        cell_K(j, i) = cell_K(i, j);
        cell_M(j, i) = cell_M(i, j);
      }
    cell->get_dof_indices(dofs);
    K.add(dofs, cell_K);
    M.add(dofs, cell_M);
  }
  sys.K = to_eigen(K);
  sys.M = to_eigen(M);

  // ---- rigid motions u = t + θ × (x − c) of each piece, interpolated at the support points
  // (exact: P_p contains the linear fields), and the unknowns at the mesh vertices ----
  int pieces = 0;
  const std::vector<int> piece = vertex_pieces(mesh, &pieces);
  const Eigen::Vector3d c = mesh.vertices.colwise().mean().transpose();
  const double scale = std::max(1e-300, (mesh.vertices.rowwise() - c.transpose()).rowwise().norm().maxCoeff());
  sys.rigid_motions = Eigen::MatrixXd::Zero(n_dofs, 6 * pieces);
  sys.vertex_dofs = decltype(sys.vertex_dofs)::Constant(mesh.vertices.rows(), 3, -1);
  const Quadrature<3> at_support(fe.get_unit_support_points());
  FEValues<3> support_values(mapping, fe, at_support, update_quadrature_points);
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    support_values.reinit(cell);
    cell->get_dof_indices(dofs);
    const int p = piece[size_t(cell->vertex_index(0))];
    for (unsigned i = 0; i < n; ++i) {
      const unsigned comp = fe.system_to_component_index(i).first;
      const Point<3> x = support_values.quadrature_point(i);
      const Eigen::Vector3d r = (Eigen::Vector3d(x[0], x[1], x[2]) - c) / scale;
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[comp] = 1;
      sys.rigid_motions(dofs[i], 6 * p + comp) = 1;  // translation along comp
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d axis = Eigen::Vector3d::Zero();
        axis[a] = 1;
        sys.rigid_motions(dofs[i], 6 * p + 3 + a) = axis.cross(r).dot(e);  // rotation about axis a
      }
    }
    // The first four base shape functions of FE_SimplexP are the vertex ones, in vertex order.
    for (unsigned v = 0; v < 4; ++v)
      for (unsigned comp = 0; comp < 3; ++comp)
        sys.vertex_dofs(cell->vertex_index(v), comp) = (long long)dofs[fe.component_to_system_index(comp, v)];
  }
  if ((sys.vertex_dofs.array() < 0).any()) throw std::logic_error("assemble_solid_system: a vertex is in no tetrahedron");
  sys.seconds = wall_seconds() - t0;
  return sys;
}

ModalModel compute_solid_modes(const TetMesh& mesh, const Material& material, const SolidModesOptions& options,
                               SolidModesReport* report) {
  SolidSystem sys = assemble_solid_system(mesh, material, options.fe_degree);
  spdlog::info("solid model: {} tetrahedra, {} vertices, P{} elements, {} unknowns; assembled in {:.2f} s",
               mesh.tetrahedra.rows(), mesh.vertices.rows(), options.fe_degree, sys.K.rows(), sys.seconds);
  EigenSolveOptions solve = options.solve;
  solve.expected_rigid_modes = int(sys.rigid_motions.cols());
  EigenSolveResult solved = solve_generalized_modes(sys.K, sys.M, sys.rigid_motions, solve);

  ModalModel model;
  model.mesh.vertices = mesh.vertices;
  model.mesh.triangles = mesh.surface_triangles;
  model.tetrahedra = mesh.tetrahedra;
  model.material = material;
  model.material.thickness = 0;
  model.kind = "solid";
  model.closed = true;
  model.fe_degree = options.fe_degree;
  model.rigid_modes_removed = solved.rigid_modes_removed;
  model.eigenvalues = solved.eigenvalues;
  model.residuals = solved.residuals;
  const int r = int(solved.eigenvalues.size());
  const Eigen::Index N = mesh.vertices.rows();
  model.shapes.resize(size_t(r));
  for (int i = 0; i < r; ++i) {
    model.shapes[size_t(i)].resize(N, 3);
    for (Eigen::Index v = 0; v < N; ++v)
      for (int comp = 0; comp < 3; ++comp) model.shapes[size_t(i)](v, comp) = solved.vectors(sys.vertex_dofs(v, comp), i);
  }
  if (report) {
    report->assembly_seconds = sys.seconds;
    report->unknowns = sys.K.rows();
    report->tetrahedra = mesh.tetrahedra.rows();
    // Σ over pieces of tᵀ M t for the x-translation t = ρ V (the consistent mass keeps the mass).
    for (Eigen::Index c = 0; c < sys.rigid_motions.cols(); c += 6) {
      const Eigen::VectorXd tx = sys.rigid_motions.col(c);
      report->total_mass += tx.dot(sys.M * tx);
    }
    solved.vectors.resize(0, 0);
    report->solve = std::move(solved);
  }
  return model;
}

}  // namespace shellsound
