#include "synthesis/object_dynamics.h"

#include "common/error.h"
#include "synthesis/nonlinear/modal_derivatives.h"

namespace shellsound {

Eigen::VectorXd modal_damping(const ModalModel& model, const acoustics::FfatMaps* maps, bool radiation_damping) {
  Eigen::VectorXd d = model.material.mass_damping + model.material.stiffness_damping * model.eigenvalues.array();
  if (radiation_damping && maps)
    for (int i = 0; i < model.num_modes(); ++i) d[i] += maps->radiation_damping.at(size_t(i));
  return d;
}

ModalImpulse modal_impulse(const ModalModel& model, int vertex, const Eigen::Vector3d& J, double time) {
  ModalImpulse m;
  m.time = time;
  m.modal.resize(model.num_modes());
  for (int i = 0; i < model.num_modes(); ++i) m.modal[i] = model.shapes[size_t(i)].row(vertex).dot(J.transpose());
  return m;
}

void truncate_modes(ModalModel& model, int r) {
  if (r >= model.num_modes()) return;
  model.eigenvalues.conservativeResize(r);
  model.residuals.conservativeResize(r);
  model.shapes.resize(size_t(r));
  if (model.edge_angles.rows() > r) model.edge_angles.conservativeResize(r, Eigen::NoChange);
}

ObjectDynamics build_object_dynamics(const ModalModel& model, const acoustics::FfatMaps* maps,
                                     const Eigen::Vector3d& listener, double sample_rate,
                                     const std::vector<SceneImpact>& impacts, const ObjectDynamicsOptions& options) {
  ObjectDynamics d;
  d.oscillators.lambda = model.eigenvalues;
  d.oscillators.damping = modal_damping(model, maps, options.radiation_damping);
  d.oscillators.sample_rate = sample_rate;
  d.transfer = listener_transfer(model, maps, options.transfer, options.sum, listener, options.air);
  if (maps && options.transfer == TransferModel::ffat) warn_if_listener_inside_maps(*maps, listener);
  for (const auto& imp : impacts) d.impulses.push_back(modal_impulse(model, imp.vertex, imp.impulse, imp.time));
  d.nonlinear_options = options.nonlinear_options;
  if (options.cubature) attach_nonlinear_remainder(model, *options.cubature, d, options.cubature_storage);
  return d;
}

void attach_nonlinear_remainder(const ModalModel& model, const CubatureRule& rule, ObjectDynamics& d,
                                CubatureStorage storage) {
  int modes = 0;
  for (int j : rule.mode_index) modes += j >= 0;
  if (modes != model.num_modes())
    throw std::logic_error("attach_nonlinear_remainder: the model must hold exactly the rule's modes");
  const ReducedBasis basis = cubature_basis(model, modes, rule.derivative_source_modes);
  if (basis.mode_index != rule.mode_index)
    throw InputError("the cubature rule's basis (" + std::to_string(rule.num_modes) +
                         " columns) is not the one this model rebuilds (" + std::to_string(basis.dimension()) + ")",
                     "retrain it: shellsound cubature ... --derivatives " + std::to_string(rule.derivative_source_modes));
  std::shared_ptr<const ReducedRemainder> remainder = make_cubature_remainder(model, basis, rule, storage);
  d.remainder = [remainder](const Eigen::VectorXd& q, Eigen::VectorXd* force) { return remainder->evaluate(q, force); };
  d.remainder_owner = remainder;
  d.nonlinear = true;
  // Augmentation columns: their own λ and Rayleigh damping, silent, no impulse, held
  // quasi-statically (synthesis/nonlinear/nonlinear_synthesis.h).
  const int r = basis.dimension();
  if (r > modes) {
    auto grow = [&](Eigen::VectorXd& v, const Eigen::VectorXd& tail) {
      v.conservativeResize(r);
      v.tail(r - modes) = tail;
    };
    const Eigen::VectorXd lam = basis.eigenvalues.tail(r - modes);
    grow(d.oscillators.lambda, lam);
    grow(d.oscillators.damping,
         (model.material.mass_damping + model.material.stiffness_damping * lam.array()).matrix());
    d.transfer.conservativeResize(r);
    d.transfer.tail(r - modes).setZero();
    for (auto& j : d.impulses) grow(j.modal, Eigen::VectorXd::Zero(r - modes));
  }
  d.nonlinear_options.quasi_static.assign(size_t(r), false);
  for (int c = modes; c < r; ++c) d.nonlinear_options.quasi_static[size_t(c)] = true;
}

std::vector<double> render_object(const ObjectDynamics& d, int num_samples, RenderStats* stats) {
  RenderStats st;
  for (bool s : d.nonlinear_options.quasi_static) st.derivative_coordinates += s;
  st.modes = int(d.oscillators.lambda.size()) - st.derivative_coordinates;
  const auto why = modes_that_cannot_ring(d.oscillators);
  for (int i = 0; i < st.modes; ++i) st.modes_silent += !why[size_t(i)].empty();
  std::vector<double> out;
  if (!d.nonlinear) {
    out = synthesize_linear(d.oscillators, d.impulses, d.transfer, num_samples);
  } else {
    NonlinearSynthesisResult r =
        synthesize_nonlinear(d.oscillators, d.impulses, d.transfer, num_samples, d.remainder, d.nonlinear_options);
    st.substeps = r.substeps;
    st.input_energy = r.input_energy;
    st.max_energy = r.max_energy;
    st.extra_sweeps_per_step = double(r.extra_sweeps) / (double(num_samples) * r.substeps);
    out = std::move(r.samples);
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace shellsound
