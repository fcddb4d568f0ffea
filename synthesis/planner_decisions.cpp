#include "synthesis/planner_decisions.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/format.h"
#include "synthesis/cost_models.h"

namespace shellsound {
namespace {

// "auto", and not the --compare linear variant: the estimate decides.
bool nonlinear_is_automatic(const ObjectFacts& f) { return f.nonlinear == "auto" && !f.force_linear; }

int derivative_vectors(const PlannerSettings& s) { return s.derivative_sources * (s.derivative_sources + 1) / 2; }

}  // namespace

ModeSelection select_modes(const ObjectFacts& f, const PlannerSettings& s) {
  const double nyquist = 0.5 * f.sample_rate;
  ModeSelection m;
  m.band_lo_hz = f.band_lo_hz;
  m.band_top_hz = f.band_hi_hz > 0 ? std::min(f.band_hi_hz, nyquist) : nyquist;
  m.mode_cap = f.max_modes > 0 ? f.max_modes : s.mode_cap;
  return m;
}

PlanStep plan_modes(const ObjectFacts& f, const PlannerSettings& s) {
  const ModeSelection m = select_modes(f, s);
  const std::string detail = "modes below " + fmt("%.0f", m.band_top_hz) + " Hz, at most " + std::to_string(m.mode_cap) +
                             (f.shell ? " (thin shell, mid-edge bending)" : " (solid, P2 tetrahedra)");
  std::string reason = f.band_hi_hz > 0 ? "the object's band tops at " + fmt("%.0f", f.band_hi_hz) + " Hz"
                                        : "no band given: up to Nyquist";
  reason += f.max_modes > 0 ? "; effects.max_modes" : "; the planner's mode cap " + std::to_string(s.mode_cap);
  return {f.name, "modes", "compute", detail, reason, estimate_modes_seconds(f.triangles, m.mode_cap, !f.shell)};
}

std::string mode_cap_warning(const ObjectFacts& f, const PlannerSettings& s) {
  const ModeSelection m = select_modes(f, s);
  if (f.frequencies_hz.empty() || int(f.frequencies_hz.size()) < m.mode_cap) return "";
  return f.name + ": the mode cap (" + std::to_string(m.mode_cap) + ") ends the modes at " +
         fmt("%.0f", f.frequencies_hz.back()) + " Hz, below the band's top " + fmt("%.0f", m.band_top_hz) +
         " Hz (raise effects.max_modes for more)";
}

int expected_modes(const ObjectFacts& f, const PlannerSettings& s) {
  return f.modes_known ? int(f.frequencies_hz.size()) : select_modes(f, s).mode_cap;
}

// Excitation: the modes' impulse energies ½ Σ (J_i S_i)², listener-independent.
std::vector<int> excited_modes(const ObjectFacts& f, const PlannerSettings& s) {
  std::vector<int> mapped;
  if (!f.impacts_known) return mapped;
  const std::vector<double>& energy = f.mode_energies;
  const double top = energy.empty() ? 0 : *std::max_element(energy.begin(), energy.end());
  for (size_t i = 0; i < energy.size() && i < f.frequencies_hz.size(); ++i)
    if (top > 0 && energy[i] >= top * std::pow(10.0, s.excitation_db / 10) && f.frequencies_hz[i] >= f.band_lo_hz)
      mapped.push_back(int(i));
  return mapped;
}

bool reads_infinite_plate_estimate(const ObjectFacts& f) { return !f.impacts_known && nonlinear_is_automatic(f) && f.shell; }

NonlinearDecision decide_nonlinear(const ObjectFacts& f, const PlannerSettings& s) {
  NonlinearDecision d;
  if (!f.impacts_known) {
    if (!nonlinear_is_automatic(f)) return d;
    if (!f.shell) {
      d.reason = "solids are synthesized linearly";
      return d;
    }
    d.peak_deflection_over_thickness = f.peak_deflection_over_thickness;
    d.on = d.peak_deflection_over_thickness >= s.nonlinear_threshold;
    d.reason = "estimated peak deflection " + fmt("%.3g", d.peak_deflection_over_thickness) + " h (infinite-plate estimate" +
               (f.dropped ? "; the drop's impacts are not known yet" : "") + ") " + (d.on ? ">= " : "< ") +
               fmt("%.2g", s.nonlinear_threshold) + " h";
    return d;
  }
  if (!f.shell || f.from_artifacts) {
    d.on = (f.artifacts_nonlinear || f.nonlinear == "on") && !f.force_linear && (f.has_cubature || !f.from_artifacts);
    d.reason = f.from_artifacts ? "as the scene says" : "solids are synthesized linearly";
    return d;
  }
  d.peak_deflection_over_thickness = f.peak_deflection_over_thickness;
  if (nonlinear_is_automatic(f)) {
    d.on = d.peak_deflection_over_thickness >= s.nonlinear_threshold;
    d.reason = "peak deflection " + fmt("%.3g", d.peak_deflection_over_thickness) +
               " h (linear modal response at the struck vertex) " + (d.on ? ">= " : "< ") +
               fmt("%.2g", s.nonlinear_threshold) + " h";
  } else {
    d.on = f.nonlinear == "on" && !f.force_linear;
    d.reason = "effects.nonlinear is \"" + f.nonlinear + "\"";
  }
  return d;
}

int coupled_modes(const ObjectFacts& f, const PlannerSettings& s) { return std::min(s.nonlinear_modes, expected_modes(f, s)); }

NonlinearPlan plan_nonlinear(const ObjectFacts& f, const NonlinearDecision& d, const PlannerSettings& s) {
  std::string reason;
  if (f.force_linear) reason = "--compare variant: linear";
  else if (f.nonlinear == "on") reason = "effects.nonlinear is \"on\"";
  else if (f.nonlinear == "off") reason = "effects.nonlinear is \"off\"";
  else reason = d.reason + (f.impacts_known ? "" : " (decided again once the modes and impacts are known)");
  NonlinearPlan p;
  p.on = d.on || (f.nonlinear == "on" && !f.force_linear);
  if (f.from_artifacts) {
    p.step = {f.name, "nonlinear", p.on ? "use" : "skip", p.on ? f.artifacts_cubature : "linear modal synthesis", reason, 0};
    return p;
  }
  p.modes = coupled_modes(f, s);
  p.derivative_vectors = derivative_vectors(s);
  const int basis = p.modes + p.derivative_vectors;
  p.step = {f.name, "cubature", p.on ? "compute" : "skip",
            p.on ? std::to_string(p.modes) + " modes + " + std::to_string(p.derivative_vectors) + " modal derivatives, at most " +
                       std::to_string(s.cubature_max_points) + " points"
                 : "linear modal synthesis",
            reason, p.on ? estimate_cubature_seconds(f.triangles, basis, p.derivative_vectors, s.cubature_max_points) : 0};
  return p;
}

namespace {

// The maps' seconds: the transfer's cost model over the modes to map (all modes when none are
// chosen yet) once the modes exist; per mode before.
double maps_seconds(const ObjectFacts& f, const std::vector<int>& mapped, int n) {
  if (!f.modes_known || !f.transfer_seconds) return n * estimate_map_seconds(f.closed);
  std::vector<int> modes = mapped;
  if (modes.empty())
    for (int i = 0; i < int(f.frequencies_hz.size()); ++i) modes.push_back(i);
  return modes.empty() ? 0.0 : f.transfer_seconds(modes);
}

}  // namespace

TransferDecision decide_transfer(const ObjectFacts& f, const PlannerSettings& s) {
  if (f.force_monopole) return {"monopole", "--compare variant: monopole"};
  if (f.from_artifacts)
    return {!f.artifacts_transfer.empty() ? f.artifacts_transfer : (f.artifacts_ffat.empty() ? "monopole" : "ffat"),
            "the scene names the transfer model" + std::string(f.artifacts_ffat.empty() ? "" : " and its maps")};
  if (f.transfer != "auto") return {f.transfer, "effects.transfer is \"" + f.transfer + "\""};
  const std::vector<int> mapped = excited_modes(f, s);
  const int n = f.modes_known ? int(mapped.empty() ? f.frequencies_hz.size() : mapped.size()) : select_modes(f, s).mode_cap;
  const double est = maps_seconds(f, mapped, n);
  if (!f.closed)
    return {"monopole",
            "auto: an open shell's FFAT maps (a two-sided screen, validated on the oscillating disk) "
            "are estimated at " + fmt("%.0f", est) + " s, and the planner does not buy them yet "
            "(docs/scene-format.md, \"What the planner decides\"); ask for "
            "\"transfer\": \"ffat\" to compute them. The monopole model is Harmonic Shells' comparison "
            "model: its level is one arbitrary constant"};
  if (est > s.transfer_budget_s)
    return {"monopole", "auto: maps estimated at " + fmt("%.0f", est) + " s, over the " + fmt("%.0f", s.transfer_budget_s) +
                            " s budget (the monopole model's level is one arbitrary constant)"};
  return {"ffat", "auto: a closed object, maps estimated at " + fmt("%.0f", est) + " s"};
}

PlanStep plan_transfer(const ObjectFacts& f, const TransferDecision& d, const PlannerSettings& s) {
  if (f.from_artifacts) return {f.name, "transfer", "use", d.model == "ffat" ? f.artifacts_ffat : d.model, d.reason, 0};
  if (d.model != "ffat") return {f.name, "transfer", "skip", d.model + " model", d.reason, 0};
  const int n_maps = f.impacts_known ? int(excited_modes(f, s).size()) : expected_modes(f, s);
  return {f.name, "transfer", "compute",
          "FFAT maps (preset " + s.transfer_preset + ") for " + std::to_string(n_maps) + " modes" +
              (f.impacts_known ? "" : " at most (the modes excited within " + fmt("%.0f", -s.excitation_db) +
                                          " dB of the strongest: decided once the modes exist)"),
          d.reason, maps_seconds(f, f.impacts_known ? excited_modes(f, s) : std::vector<int>(), n_maps)};
}

PlanStep plan_synthesis(const SynthesisFacts& f, const PlannerSettings& s) {
  double audio_modes = 0;
  for (const auto& o : f.objects) audio_modes += o.modes;
  double nonlinear_cost = 0, rebuild_seconds = 0;  // s per sample; s
  for (const auto& o : f.objects)
    if (o.nonlinear) {
      const int vectors = derivative_vectors(s), basis = s.nonlinear_modes + vectors;
      nonlinear_cost += estimate_nonlinear_seconds_per_sample(basis, s.cubature_max_points);
      rebuild_seconds += estimate_derivative_seconds(o.triangles, vectors);
    }
  return {"", "synthesis", "compute",
          std::to_string(f.listeners) + " listener(s), " + fmt("%.3g", f.duration_s) + " s at " + std::to_string(f.sample_rate) +
              " Hz",
          "the sound is always rendered (it depends on the listener)",
          rebuild_seconds +
              estimate_synthesis_seconds(int(audio_modes), f.duration_s, f.listeners, f.sample_rate, nonlinear_cost)};
}

}  // namespace shellsound
