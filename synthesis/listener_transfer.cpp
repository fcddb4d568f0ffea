#include "synthesis/listener_transfer.h"

#include <Eigen/Geometry>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/error.h"

namespace shellsound {

constexpr double kPi = 3.14159265358979323846;

TransferModel parse_transfer_model(const std::string& s) {
  if (s == "ffat") return TransferModel::ffat;
  if (s == "monopole") return TransferModel::monopole;
  if (s == "volume_monopole") return TransferModel::volume_monopole;
  throw InputError("unknown transfer model '" + s + "'", "use ffat, monopole or volume_monopole");
}

std::string to_string(TransferModel m) {
  switch (m) {
    case TransferModel::ffat: return "ffat";
    case TransferModel::monopole: return "monopole";
    case TransferModel::volume_monopole: return "volume_monopole";
  }
  return "?";
}

ListenerSum parse_listener_sum(const std::string& s) {
  if (s == "phase") return ListenerSum::phase_correct;
  if (s == "magnitude") return ListenerSum::magnitude;
  throw InputError("unknown listener sum '" + s + "'", "use phase (the phase-correct sum, docs/theory.md §0) or magnitude");
}

Eigen::VectorXd modal_volume_velocity(const ModalModel& model) {
  const auto& V = model.mesh.vertices;
  const auto& T = model.mesh.triangles;
  Eigen::VectorXd vol = Eigen::VectorXd::Zero(model.num_modes());
  for (int t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3d a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
    const Eigen::Vector3d area_normal = 0.5 * (b - a).cross(c - a);  // |n| = area
    // P1 displacement: the triangle's mean φ·n is the mean of its vertices' values.
    for (int i = 0; i < model.num_modes(); ++i) {
      const auto& S = model.shapes[i];
      const Eigen::Vector3d mean = (S.row(T(t, 0)) + S.row(T(t, 1)) + S.row(T(t, 2))).transpose() / 3.0;
      vol[i] += mean.dot(area_normal);
    }
  }
  return vol;
}

void warn_if_listener_inside_maps(const acoustics::FfatMaps& maps, const Eigen::Vector3d& listener) {
  // A map holds its field from its innermost sample radius outwards (a non-spherical object's
  // may start well beyond its bounding sphere: docs/performance.md, "The 50-mode model"); inside it the
  // terms extrapolate.
  const double distance = (listener - maps.center).norm();
  int inside = 0;
  double farthest = 0;
  for (const acoustics::FfatModeMap& m : maps.modes)
    if (!m.radii.empty() && distance < m.radii.front()) {
      ++inside;
      farthest = std::max(farthest, m.radii.front());
    }
  if (inside > 0)
    spdlog::warn("the listener, {:.3g} m from the maps' centre, is inside the innermost sample radius of {} of {} "
                 "modes' maps (up to {:.3g} m): their terms extrapolate there; place it beyond {:.3g} m for the "
                 "maps' accuracy",
                 distance, inside, maps.modes.size(), farthest, farthest);
}

Eigen::VectorXcd listener_transfer(const ModalModel& model, const acoustics::FfatMaps* maps, TransferModel transfer,
                                   ListenerSum sum, const Eigen::Vector3d& listener, const AirProperties& air) {
  const int r = model.num_modes();
  Eigen::VectorXcd c(r);
  const Eigen::Vector3d center = maps ? maps->center
                                      : Eigen::Vector3d(0.5 * (model.mesh.vertices.colwise().minCoeff() +
                                                               model.mesh.vertices.colwise().maxCoeff())
                                                                  .transpose());
  const double distance = (listener - center).norm();
  if (!(distance > 0)) throw InputError("the listener is at the object's centre", "place the listener outside the object");
  Eigen::VectorXd volume;
  if (transfer == TransferModel::volume_monopole) volume = modal_volume_velocity(model);
  for (int i = 0; i < r; ++i) {
    const double omega = std::sqrt(model.eigenvalues[i]);
    const double k = omega / (maps ? maps->sound_speed : air.sound_speed);
    const std::complex<double> outgoing = std::exp(std::complex<double>(0, k * distance)) / distance;
    switch (transfer) {
      case TransferModel::ffat:
        if (!maps || int(maps->modes.size()) != r) throw std::logic_error("listener_transfer: maps missing or of another size");
        if (distance <= maps->bounding_radius)
          throw InputError("the listener is " + std::to_string(distance) + " m from the maps' centre, inside their bounding sphere (" +
                               std::to_string(maps->bounding_radius) + " m)",
                           "place the listener outside the object's bounding sphere");
        c[i] = maps->modes[i].pressure(listener - center);
        break;
      case TransferModel::monopole: c[i] = k * outgoing; break;
      case TransferModel::volume_monopole: c[i] = -air.density * omega * omega * volume[i] * outgoing / (4 * kPi); break;
    }
    if (sum == ListenerSum::magnitude) c[i] = std::abs(c[i]);
  }
  return c;
}

}  // namespace shellsound
