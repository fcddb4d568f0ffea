#include "synthesis/object_strikes.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "synthesis/object_dynamics.h"

namespace shellsound {
namespace {

constexpr double kTwoPi = 2 * M_PI;

Eigen::Vector3d vertex_normal(const TriMesh& m, int v) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int t = 0; t < m.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c)
      if (m.triangles(t, c) == v) {
        const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                              d = m.vertices.row(m.triangles(t, 2));
        n += (b - a).cross(d - a);  // area-weighted
      }
  return n.norm() > 0 ? n.normalized() : Eigen::Vector3d(0, 0, 1);
}

}  // namespace

// ---- impacts: vertex, impulse vector, contact model ----
std::vector<ObjectStrike> resolve_strikes(const std::vector<SceneImpact>& impacts, const std::string& object,
                                          const ModalModel& model, const TriMesh& surface, bool shell,
                                          bool from_artifacts, const DropResult* drop) {
  std::vector<ObjectStrike> strikes;
  for (size_t j = 0; j < impacts.size(); ++j) {
    const SceneImpact& imp = impacts[j];
    if (imp.object != object) continue;
    ObjectStrike st;
    st.source = "impact " + std::to_string(j);
    st.vertex = imp.has_position ? nearest_vertex(model.mesh, imp.position)
                                 : (shell || from_artifacts ? imp.vertex
                                                            : nearest_vertex(model.mesh, surface.vertices.row(imp.vertex)));
    const Eigen::Vector3d dir = imp.has_direction ? imp.direction : Eigen::Vector3d(-vertex_normal(model.mesh, st.vertex));
    const bool ideal_default = from_artifacts && imp.speed == 0;
    const double h = shell ? model.material.thickness : 0.0;
    // A vector impulse (also when the impact was built in code with only `impulse` set).
    const bool vector_given = imp.has_impulse_vector || (imp.impulse_magnitude == 0 && imp.speed == 0);
    double J = vector_given ? imp.impulse.norm() : imp.impulse_magnitude;
    const Material ball = load_material(imp.impactor.material);
    const double mass =
        imp.impactor.mass > 0 ? imp.impactor.mass : ball.density * 4.0 / 3.0 * M_PI * std::pow(imp.impactor.radius, 3);
    if (imp.speed > 0) {
      st.contact = ball_contact(mass, imp.impactor.radius, ball, model.material, h, imp.speed);
      J = st.contact.impulse;
    } else if (imp.contact_duration >= 0) {
      st.contact = half_sine_contact(J, imp.contact_duration);
    } else if (ideal_default || !(J > 0)) {
      st.contact = half_sine_contact(J, 0.0);  // v1: ideal impulses
    } else {
      st.contact = ball_contact_for_impulse(mass, imp.impactor.radius, ball, model.material, h, J);
    }
    st.J = vector_given ? imp.impulse : Eigen::Vector3d(J * dir);
    st.time = imp.time;
    strikes.push_back(st);
  }
  if (drop) {
    for (const auto& di : drop->impacts) {
      ObjectStrike st;
      st.source = "drop";
      st.vertex = di.vertex;
      st.J = di.impulse_body;
      st.time = di.time;
      // A ground contact: the object (mass M ≫ nothing) meets a rigid floor; Hertz between the
      // object's material and a steel floor at the approach speed, with the shell's yield.
      const Material floor = load_material("steel");
      st.contact = ball_contact_for_impulse(std::max(1e-6, di.impulse_world.norm() / std::max(di.approach_speed, 1e-3) / 2),
                                            0.01, floor, model.material, shell ? model.material.thickness : 0.0,
                                            di.impulse_world.norm());
      if (st.J.norm() > 0) strikes.push_back(st);
    }
    std::sort(strikes.begin(), strikes.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  }
  return strikes;
}

std::vector<ModalImpulse> modal_impulses(const std::vector<ObjectStrike>& strikes, const ModalModel& model) {
  std::vector<ModalImpulse> out;
  for (const auto& st : strikes) {
    ModalImpulse m = modal_impulse(model, st.vertex, st.J, st.time + st.contact.centroid);
    for (int i = 0; i < model.num_modes(); ++i) m.modal[i] *= st.contact.spectrum(std::sqrt(std::max(model.eigenvalues[i], 0.0)));
    out.push_back(m);
  }
  return out;
}

double estimated_impulse(const SceneImpact& imp, const Material& surface, bool shell) {
  if (imp.has_impulse_vector || (imp.impulse_magnitude == 0 && imp.speed == 0)) return imp.impulse.norm();
  if (imp.impulse_magnitude > 0) return imp.impulse_magnitude;
  const Material ball = load_material(imp.impactor.material);
  const double mass = imp.impactor.mass > 0 ? imp.impactor.mass : ball.density * 4.0 / 3.0 * M_PI * std::pow(imp.impactor.radius, 3);
  return ball_contact(mass, imp.impactor.radius, ball, surface, shell ? surface.thickness : 0.0, imp.speed).impulse;
}

// Infinite-plate drive point: the velocity jumps by J Y with the real mobility
// Y = 1 / (8 √(D ρh)), so the displacement under an impulse steps to w = J / (8 √(D ρh)).
double infinite_plate_deflection(const Material& m, double impulse) {
  const double h = m.thickness, D = m.youngs_modulus * h * h * h / (12 * (1 - m.poisson_ratio * m.poisson_ratio));
  return impulse / (8 * std::sqrt(D * m.density * h));
}

// Peak |u| at each struck vertex under its impact alone, from the linear modal response
//   u(t) = Σ_i φ_i(v) J_i S(ω_i) e^{−d_i t/2} sin(ω_d,i t) / ω_d,i,
// sampled at 32 points per period of the highest mode (a sampled sinusoid's peak is then within
// 1 − cos(π/32) = 0.5 %) over 20 periods of the lowest, at least 50 ms (modes beat: the
// largest excursion is rarely in the first period).
double linear_peak_deflection(const ModalModel& m, const std::vector<ObjectStrike>& strikes) {
  if (m.num_modes() == 0) return 0;
  const Eigen::VectorXd d = modal_damping(m, nullptr, false);
  const double w_lo = std::sqrt(std::max(m.eigenvalues[0], 1e-12)), w_hi = std::sqrt(std::max(m.eigenvalues.maxCoeff(), 1e-12));
  const double dt = kTwoPi / w_hi / 32, T = std::min(0.5, std::max(0.05, 20 * kTwoPi / w_lo));
  const int steps = int(std::min(4e5, std::ceil(T / dt)));
  double peak = 0;
  for (const auto& st : strikes) {
    std::vector<Eigen::Vector3d> a;  // per mode: φ_i(v) J_i S / ω_d
    std::vector<double> wd, half_d;
    for (int i = 0; i < m.num_modes(); ++i) {
      const double w = std::sqrt(std::max(m.eigenvalues[i], 0.0)), disc = w * w - 0.25 * d[i] * d[i];
      if (disc <= 0) continue;
      const Eigen::Vector3d phi = m.shapes[size_t(i)].row(st.vertex).transpose();
      const double Ji = phi.dot(st.J) * st.contact.spectrum(w);
      wd.push_back(std::sqrt(disc));
      half_d.push_back(0.5 * d[i]);
      a.push_back(phi * Ji / wd.back());
    }
    for (int k = 1; k <= steps; ++k) {
      const double t = k * dt;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < a.size(); ++i) u += a[i] * (std::exp(-half_d[i] * t) * std::sin(wd[i] * t));
      peak = std::max(peak, u.norm());
    }
  }
  return peak;
}

}  // namespace shellsound
