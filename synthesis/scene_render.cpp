#include "synthesis/scene_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "common/format.h"
#include "common/log.h"
#include "synthesis/listener_transfer.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/object_dynamics.h"

namespace shellsound {
namespace {

// The object's sound at every listener (world frame): one channel each.
std::vector<std::vector<double>> object_channels(const Scene& scene, const ObjectArtifacts& o, ObjectSummary* sum) {
  const int n = scene.num_samples();
  const size_t L = scene.listeners.size();
  const ModalModel& model = *o.model;  // every mode computed: the mapped ones and the others alike
  const int r_all = model.num_modes();
  // Under "ffat" each mode is heard through its map when it has one and through the calibrated
  // estimate otherwise; "estimate" is the estimate alone; the monopole models are comparisons.
  const bool ffat = o.transfer == "ffat";
  const bool estimated = (ffat || o.transfer == "estimate") && o.estimate != nullptr;
  std::vector<int> map_of(size_t(r_all), -1);  // mode -> its map in o.maps, -1 for none
  if (ffat && o.maps)
    for (size_t k = 0; k < o.mapped.size() && k < o.maps->modes.size(); ++k)
      if (o.mapped[k] < r_all) map_of[size_t(o.mapped[k])] = int(k);
  if (ffat && !estimated)
    for (int i = 0; i < r_all; ++i)
      if (map_of[size_t(i)] < 0)
        throw std::logic_error("object_channels: mode " + std::to_string(i) + " has neither a map nor an estimate");
  const acoustics::FfatMaps* maps = ffat ? o.maps.get() : nullptr;
  ObjectDynamicsOptions opt;
  opt.transfer = parse_transfer_model(ffat ? "ffat" : (o.transfer == "estimate" ? "monopole" : o.transfer));
  opt.sum = parse_listener_sum(scene.sum);
  opt.radiation_damping = o.spec->radiation_damping && (ffat || estimated);
  // c_i at a body-frame point; modes below the band are not heard.
  auto transfer_at = [&](const Eigen::Vector3d& x_body) {
    Eigen::VectorXcd c(r_all);
    if (ffat || estimated) {
      for (int i = 0; i < r_all; ++i) {
        const int k = map_of[size_t(i)];
        c[i] = k >= 0 ? maps->modes[size_t(k)].pressure(x_body - maps->center) : o.estimate->pressure(i, x_body);
        if (opt.sum == ListenerSum::magnitude) c[i] = std::abs(c[i]);
      }
    } else {
      c = listener_transfer(model, nullptr, opt.transfer, opt.sum, x_body, opt.air);
    }
    for (int k = 0; k < r_all; ++k)
      if (model.frequency_hz(k) < o.band_lo) c[k] = 0;
    return c;
  };
  ModalOscillators osc;
  osc.lambda = model.eigenvalues;
  osc.damping = modal_damping(model, nullptr, false);
  if (opt.radiation_damping)
    for (int i = 0; i < r_all; ++i) {
      const int k = map_of[size_t(i)];
      osc.damping[i] += k >= 0 ? maps->radiation_damping.at(size_t(k)) : o.estimate_damping[i];
    }
  osc.sample_rate = double(scene.sample_rate);
  sum->mode_radiation_damping.assign(size_t(r_all), 0.0);
  if (opt.radiation_damping)
    for (int i = 0; i < r_all; ++i)
      sum->mode_radiation_damping[size_t(i)] = map_of[size_t(i)] >= 0 ? maps->radiation_damping.at(size_t(map_of[size_t(i)]))
                                                                     : o.estimate_damping[i];
  // Measured decay times replace the damping of their modes: d = 2 ln(1000) / T60.
  for (const auto& ov : o.spec->damping) {
    if (ov.mode >= r_all)
      throw InputError(scene.path + ": " + o.where + "/damping: mode " + std::to_string(ov.mode) + " is beyond the " +
                           std::to_string(r_all) + " modes computed",
                       "give a mode index below " + std::to_string(r_all));
    osc.damping[ov.mode] = 2 * std::log(1000.0) / ov.t60;
    sum->mode_radiation_damping[size_t(ov.mode)] = 0;  // a measured decay is all of it
  }
  sum->mode_other_damping.resize(size_t(r_all));
  for (int i = 0; i < r_all; ++i) sum->mode_other_damping[size_t(i)] = osc.damping[i] - sum->mode_radiation_damping[size_t(i)];
  const std::vector<ModalImpulse> impulses = modal_impulses(o.strikes, model);
  sum->mode_impulse_energy.assign(size_t(r_all), 0.0);
  for (const auto& imp : impulses)
    for (int i = 0; i < r_all; ++i) sum->mode_impulse_energy[size_t(i)] += 0.5 * imp.modal[i] * imp.modal[i];
  sum->modes = model.num_modes();
  sum->modes_mapped = 0;
  for (const int k : map_of) sum->modes_mapped += k >= 0;
  sum->modes_silent = 0;
  for (const auto& w : modes_that_cannot_ring(osc)) sum->modes_silent += !w.empty();
  std::vector<std::vector<double>> channels;

  // The transfer to each listener: fixed, or (a dropped object moves) one column per block of
  // 256 samples, the listener's direction in the body frame following the object.
  const int block = 256, blocks = (n + block - 1) / block;
  std::vector<Eigen::VectorXcd> c;
  std::vector<Eigen::MatrixXcd> C;
  if (o.drop) {
    // The drop happens where the object's pose puts it on the floor (the simulation is at x = y = 0).
    const Eigen::Vector3d offset(o.spec->pose.position.x(), o.spec->pose.position.y(), 0.0);
    for (size_t k = 0; k < L; ++k) {
      Eigen::MatrixXcd ck(model.num_modes(), blocks + 1);
      Eigen::Vector3d closest = Eigen::Vector3d::Constant(HUGE_VAL);  // body frame
      for (int b = 0; b <= blocks; ++b) {
        const BodyPose pose = pose_at(*o.drop, double(b) * block / scene.sample_rate);
        const Eigen::Vector3d x = pose.rotation.transpose() * (scene.listeners[k] - pose.translation - offset);
        ck.col(b) = transfer_at(x);
        if (maps && opt.transfer == TransferModel::ffat && (x - maps->center).norm() < (closest - maps->center).norm()) closest = x;
      }
      if (maps && opt.transfer == TransferModel::ffat) warn_if_listener_inside_maps(*maps, closest);  // once, at the closest approach
      C.push_back(ck);
    }
  } else {
    for (size_t k = 0; k < L; ++k) {
      const Eigen::Vector3d x = o.spec->pose.to_body(scene.listeners[k]);
      c.push_back(transfer_at(x));
      if (maps && opt.transfer == TransferModel::ffat) warn_if_listener_inside_maps(*maps, x);
    }
  }
  // Linear synthesis of modes [first, first + count) into every channel.
  auto add_linear = [&](int first, int count) {
    ModalOscillators part;
    part.sample_rate = osc.sample_rate;
    part.lambda = osc.lambda.segment(first, count);
    part.damping = osc.damping.segment(first, count);
    std::vector<ModalImpulse> imp = impulses;
    for (auto& m : imp) m.modal = Eigen::VectorXd(m.modal.segment(first, count));
    for (size_t k = 0; k < L; ++k) {
      const std::vector<double> y = o.drop ? synthesize_linear_varying(part, imp, C[k].middleRows(first, count), block, n)
                                           : synthesize_linear(part, imp, c[k].segment(first, count), n);
      if (channels.size() <= k) channels.emplace_back(size_t(n), 0.0);
      for (int s = 0; s < n; ++s) channels[k][size_t(s)] += y[size_t(s)];
    }
  };
  if (!o.nonlinear || !o.cubature) {
    add_linear(0, model.num_modes());
    return channels;
  }

  // Nonlinear: the rule's r modes coupled through the cubature (integrated once for all
  // listeners); the modes above r stay linear.
  const int r = o.nonlinear_modes, rest = model.num_modes() - r;
  ModalModel low = model;
  truncate_modes(low, r);
  ObjectDynamics dn;
  dn.oscillators.lambda = osc.lambda.head(r);
  dn.oscillators.damping = osc.damping.head(r);
  dn.oscillators.sample_rate = osc.sample_rate;
  dn.transfer = o.drop ? Eigen::VectorXcd(C[0].col(0).head(r)) : Eigen::VectorXcd(c[0].head(r));
  for (const auto& imp : impulses) dn.impulses.push_back({imp.time, Eigen::VectorXd(imp.modal.head(r))});
  attach_nonlinear_remainder(low, *o.cubature, dn);  // grows everything by the derivative coordinates
  const int aug = int(dn.transfer.size()) - r;
  for (size_t k = 1; k < L; ++k) {
    Eigen::VectorXcd ck = Eigen::VectorXcd::Zero(r + aug);
    ck.head(r) = o.drop ? Eigen::VectorXcd(C[k].col(0).head(r)) : Eigen::VectorXcd(c[k].head(r));
    dn.nonlinear_options.extra_transfers.push_back(ck);
  }
  if (o.drop) {
    dn.nonlinear_options.transfer_block = block;
    for (size_t k = 0; k < L; ++k) {
      Eigen::MatrixXcd ck = Eigen::MatrixXcd::Zero(r + aug, blocks + 1);  // derivative coordinates are silent
      ck.topRows(r) = C[k].topRows(r);
      dn.nonlinear_options.varying_transfers.push_back(ck);
    }
  }
  NonlinearSynthesisResult res =
      synthesize_nonlinear(dn.oscillators, dn.impulses, dn.transfer, n, dn.remainder, dn.nonlinear_options);
  sum->substeps = res.substeps;
  sum->derivative_coordinates = aug;
  channels.push_back(std::move(res.samples));
  for (auto& e : res.extra_samples) channels.push_back(std::move(e));
  if (rest > 0) add_linear(r, rest);
  return channels;
}

}  // namespace

void render_scene(const Scene& scene, const std::vector<const ObjectArtifacts*>& objects, std::vector<ObjectSummary> summaries,
                  SceneResult& result) {
  const int n = scene.num_samples();
  result.sample_rate = scene.sample_rate;
  result.audio_seconds = scene.duration;
  result.channels.assign(scene.listeners.size(), std::vector<double>(size_t(n), 0.0));
  const double t_syn = wall_seconds();
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectArtifacts& o = *objects[i];
    ObjectSummary& sum = summaries[i];
    sum.impacts = int(o.strikes.size());
    for (const auto& st : o.strikes) sum.contacts.push_back(st.source + " at " + fmt("%.4g", st.time) + " s: " + st.contact.description());
    const double t0 = wall_seconds();
    const std::vector<std::vector<double>> p = object_channels(scene, o, &sum);
    for (size_t k = 0; k < scene.listeners.size(); ++k)
      for (int s = 0; s < n; ++s) {
        result.channels[k][size_t(s)] += scene.gain * p[k][size_t(s)];
        sum.peak_pascal = std::max(sum.peak_pascal, std::abs(scene.gain * p[k][size_t(s)]));
      }
    sum.synthesis_seconds = wall_seconds() - t0;
    result.objects.push_back(sum);
  }
  for (const auto& ch : result.channels)
    for (double x : ch) result.peak_pascal = std::max(result.peak_pascal, std::abs(x));
  result.synthesis_seconds = wall_seconds() - t_syn;
}

}  // namespace shellsound
