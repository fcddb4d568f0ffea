#include "validation/mode_identification.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "acoustics/spherical_functions.h"

namespace shellsound {

Eigen::VectorXd vertex_weights(const ModalModel& model, double* volume) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(model.mesh.num_vertices());
  *volume = 0;
  for (Eigen::Index t = 0; t < model.tetrahedra.rows(); ++t) {
    const Eigen::Vector3d x0 = model.mesh.vertices.row(model.tetrahedra(t, 0));
    const double V = std::abs((model.mesh.vertices.row(model.tetrahedra(t, 1)).transpose() - x0)
                                  .dot((model.mesh.vertices.row(model.tetrahedra(t, 2)).transpose() - x0)
                                           .cross(model.mesh.vertices.row(model.tetrahedra(t, 3)).transpose() - x0))) / 6;
    *volume += V;
    for (int i = 0; i < 4; ++i) w[model.tetrahedra(t, i)] += model.material.density * V / 4;
  }
  return w;
}

double captured_fraction(const RowMatrixX3d& phi, const Eigen::VectorXd& w, const Eigen::MatrixXd& B) {
  const Eigen::Index N = phi.rows();
  Eigen::VectorXd y(3 * N);
  Eigen::MatrixXd A(3 * N, B.cols());
  for (Eigen::Index v = 0; v < N; ++v)
    for (int c = 0; c < 3; ++c) {
      const double s = std::sqrt(w[v]);
      y[3 * v + c] = s * phi(v, c);
      A.row(3 * v + c) = s * B.row(3 * v + c);
    }
  for (Eigen::Index j = 0; j < A.cols(); ++j) {  // column scaling for the QR's rank decision
    const double nj = A.col(j).norm();
    if (nj > 0) A.col(j) /= nj;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::VectorXd fit = A * qr.solve(y);
  return fit.squaredNorm() / y.squaredNorm();
}

Eigen::MatrixXd bar_fields(const RowMatrixX3d& X, double L, const std::string& family, int K) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * X.rows(), K + 1);
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    const std::vector<double> legendre = acoustics::normalized_legendre_table(K, 2 * X(v, 0) / L - 1);
    for (int k = 0; k <= K; ++k) {
      const double p = legendre[size_t(k * (k + 1) / 2)];
      if (family == "bending") B(3 * v + 2, k) = p;
      else if (family == "axial") B(3 * v + 0, k) = p;
      else {
        B(3 * v + 1, k) = -X(v, 2) * p;
        B(3 * v + 2, k) = X(v, 1) * p;
      }
    }
  }
  return B;
}

Eigen::MatrixXd sphere_fields(const RowMatrixX3d& X, const Eigen::Vector3d& c, double a, bool toroidal) {
  const int J = 4, per = toroidal ? 5 : 10;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * X.rows(), J * per);
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    const Eigen::Vector3d x = (X.row(v).transpose() - c) / a;
    const double r2 = x.squaredNorm();
    const Eigen::Vector3d grad[5] = {{x.y(), x.x(), 0}, {0, x.z(), x.y()}, {x.z(), 0, x.x()}, {2 * x.x(), -2 * x.y(), 0},
                                     {-2 * x.x(), -2 * x.y(), 4 * x.z()}};
    const double P[5] = {x.x() * x.y(), x.y() * x.z(), x.z() * x.x(), x.x() * x.x() - x.y() * x.y(),
                         2 * x.z() * x.z() - x.x() * x.x() - x.y() * x.y()};
    for (int j = 0; j < J; ++j) {
      const double rj = std::pow(r2, j);
      for (int p = 0; p < 5; ++p) {
        if (toroidal) {
          B.block(3 * v, j * per + p, 3, 1) = rj * x.cross(grad[p]);
        } else {
          B.block(3 * v, j * per + p, 3, 1) = rj * grad[p];
          B.block(3 * v, j * per + 5 + p, 3, 1) = rj * P[p] * x;
        }
      }
    }
  }
  return B;
}

void match_family(const ModalModel& model, const std::vector<double>& captured, const std::string& family,
                  const std::vector<double>& reference_hz, std::vector<ModeMatch>* out) {
  int order = 0;
  for (int i = 0; i < model.num_modes() && order < int(reference_hz.size()); ++i) {
    if (captured[size_t(i)] < kIdentifyFraction) continue;
    ModeMatch m;
    m.family = family;
    m.order = order + 1;
    m.mode = i;
    m.captured = captured[size_t(i)];
    m.reference_hz = reference_hz[size_t(order)];
    m.computed_hz = model.frequency_hz(i);
    m.error = m.computed_hz / m.reference_hz - 1;
    out->push_back(m);
    ++order;
  }
  for (; order < int(reference_hz.size()); ++order) {
    ModeMatch m;
    m.family = family;
    m.order = order + 1;
    m.reference_hz = reference_hz[size_t(order)];
    m.error = std::numeric_limits<double>::infinity();
    out->push_back(m);
  }
}

}  // namespace shellsound
