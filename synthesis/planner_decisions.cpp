#include "synthesis/planner_decisions.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <spdlog/spdlog.h>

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

std::vector<double> estimated_radiated_energy(const ObjectFacts& f) {
  std::vector<double> radiated;
  if (!f.impacts_known) return radiated;
  const size_t n = std::min(f.mode_energies.size(), f.frequencies_hz.size());
  radiated.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (f.frequencies_hz[i] < f.band_lo_hz) continue;
    const double rad = i < f.estimated_radiation_damping.size() ? f.estimated_radiation_damping[i] : 0.0;
    const double other = i < f.material_damping.size() ? f.material_damping[i] : 0.0;
    radiated[i] = rad + other > 0 ? f.mode_energies[i] * rad / (rad + other) : 0.0;
  }
  return radiated;
}

double transfer_budget(const ObjectFacts& f, const PlannerSettings& s) {
  return f.transfer_budget_s >= 0 ? f.transfer_budget_s : s.transfer_budget_s;
}

MapSelection select_maps(const ObjectFacts& f, const PlannerSettings& s) {
  if (f.selection) return *f.selection;
  MapSelection sel;
  sel.budget_s = transfer_budget(f, s);
  const std::vector<double> radiated = estimated_radiated_energy(f);
  double total = 0;
  for (double e : radiated) total += e;
  if (radiated.empty() || !(total > 0) || !(sel.budget_s > 0) || !f.transfer_cost) return sel;
  // Degenerate multiplets: consecutive modes within 1e-3 of the first one's frequency (a pair's
  // orientation is arbitrary: one of them alone would make the sound depend on it).
  std::vector<std::vector<int>> multiplets;
  std::vector<double> energy;
  for (int i = 0; i < int(radiated.size()); ++i) {
    if (multiplets.empty() || f.frequencies_hz[size_t(i)] > (1 + 1e-3) * f.frequencies_hz[size_t(multiplets.back().front())])
      multiplets.emplace_back(), energy.push_back(0.0);
    multiplets.back().push_back(i);
    energy.back() += radiated[size_t(i)];
  }
  sel.multiplets = int(multiplets.size());
  std::vector<size_t> order(multiplets.size());
  for (size_t m = 0; m < order.size(); ++m) order[m] = m;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return energy[a] > energy[b]; });
  // Greedy on energy per second: of the `kLookahead` most energetic multiplets not yet decided,
  // take the one that adds the most energy per added second within the budget; drop those that
  // no longer fit (an air mesh bought later only makes the others cheaper, never dearer, but the
  // search is kept short).
  constexpr size_t kLookahead = 4;
  std::vector<int> chosen;
  double carried = 0, base_seconds = 0;
  std::vector<size_t> open(order.begin(), order.end());
  while (!open.empty() && sel.evaluations < s.selection_evaluations) {
    double untried = 0;
    for (const size_t m : open) untried += energy[m];
    if (!(untried >= 5e-3 * total)) break;
    size_t best = open.size();
    double best_rate = -1;
    acoustics::TransferCost best_cost;
    std::vector<size_t> rejected;
    for (size_t j = 0; j < open.size() && j < kLookahead && sel.evaluations < s.selection_evaluations; ++j) {
      const size_t m = open[j];
      if (!(energy[m] > 0)) {
        rejected.push_back(j);
        continue;
      }
      std::vector<int> candidate = chosen;
      candidate.insert(candidate.end(), multiplets[m].begin(), multiplets[m].end());
      std::sort(candidate.begin(), candidate.end());
      const acoustics::TransferCost cost = f.transfer_cost(candidate);
      ++sel.evaluations;
      const bool memory = f.memory_bytes > 0 && cost.peak_bytes > f.memory_bytes;
      const bool fits = !memory && cost.seconds * s.transfer_cost_margin <= sel.budget_s;
      spdlog::debug("{}: maps of the multiplet at {:.1f} Hz ({} mode(s), {:.2f} % of the estimated radiated energy): {:.0f} s "
                    "with those chosen before{}",
                    f.name, f.frequencies_hz[size_t(multiplets[m].front())], multiplets[m].size(), 100 * energy[m] / total,
                    cost.seconds, memory ? ", over the memory" : (fits ? "" : ", over the budget"));
      if (memory) ++sel.multiplets_over_memory;
      if (!fits) {
        rejected.push_back(j);
        continue;
      }
      const double rate = energy[m] / std::max(1e-3, cost.seconds - base_seconds);
      if (rate > best_rate) best_rate = rate, best = j, best_cost = cost;
    }
    if (best < open.size()) {
      const size_t m = open[best];
      chosen.insert(chosen.end(), multiplets[m].begin(), multiplets[m].end());
      std::sort(chosen.begin(), chosen.end());
      carried += energy[m];
      base_seconds = best_cost.seconds;
      sel.seconds = best_cost.seconds;
      sel.peak_bytes = best_cost.peak_bytes;
      rejected.push_back(best);
    }
    if (rejected.empty()) break;  // nothing decided (the evaluations ran out)
    std::sort(rejected.rbegin(), rejected.rend());
    for (const size_t j : rejected) open.erase(open.begin() + long(j));
  }
  sel.modes = chosen;
  sel.energy_share = carried / total;
  return sel;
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

TransferDecision decide_transfer(const ObjectFacts& f, const PlannerSettings& s) {
  if (f.force_monopole) return {"monopole", "--compare variant: monopole"};
  if (f.from_artifacts)
    return {!f.artifacts_transfer.empty() ? f.artifacts_transfer : (f.artifacts_ffat.empty() ? "monopole" : "ffat"),
            "the scene names the transfer model" + std::string(f.artifacts_ffat.empty() ? "" : " and its maps")};
  if (f.transfer == "ffat") return {"ffat", "effects.transfer is \"ffat\": every mode in the band mapped"};
  if (f.transfer != "auto") return {f.transfer, "effects.transfer is \"" + f.transfer + "\""};
  const double budget = transfer_budget(f, s);
  if (!f.impacts_known)
    return {"ffat", "auto: FFAT maps for the modes that radiate the most of the scene's sound within the " +
                        fmt("%.0f", budget) + " s budget, the estimate for the rest (chosen once the modes and impacts are known)"};
  const MapSelection sel = select_maps(f, s);
  std::string reason;
  if (budget <= 0) reason = "auto: a transfer budget of 0 s: every mode through the calibrated estimate (no maps)";
  else if (sel.modes.empty())
    reason = "auto: no multiplet's maps fit the " + fmt("%.0f", budget) + " s budget (with the cost model's margin " +
             fmt("%.2g", s.transfer_cost_margin) + "): every mode through the calibrated estimate";
  else
    reason = "auto: maps for " + std::to_string(sel.modes.size()) + " modes carrying " + fmt("%.1f", 100 * sel.energy_share) +
             " % of the estimated radiated energy, estimated at " + fmt("%.0f", sel.seconds) + " s (budget " +
             fmt("%.0f", budget) + " s, margin " + fmt("%.2g", s.transfer_cost_margin) + "); the other modes through the calibrated estimate";
  if (sel.multiplets_over_memory > 0)
    reason += "; " + std::to_string(sel.multiplets_over_memory) + " multiplet(s) left out: their air mesh would not fit in memory";
  return {"ffat", reason};
}

namespace {

// "mode 3", "modes 0-1, 5, 7-9": ascending indices, runs collapsed.
std::string mode_list(const std::vector<int>& modes) {
  std::string s = modes.size() == 1 ? "mode " : "modes ";
  for (size_t i = 0; i < modes.size();) {
    size_t j = i;
    while (j + 1 < modes.size() && modes[j + 1] == modes[j] + 1) ++j;
    if (i > 0) s += ", ";
    s += std::to_string(modes[i]) + (j > i ? "-" + std::to_string(modes[j]) : "");
    i = j + 1;
  }
  return s;
}

}  // namespace

PlanStep plan_transfer(const ObjectFacts& f, const TransferDecision& d, const PlannerSettings& s) {
  if (f.from_artifacts) return {f.name, "transfer", "use", d.model == "ffat" ? f.artifacts_ffat : d.model, d.reason, 0};
  if (d.model != "ffat") return {f.name, "transfer", "skip", d.model + " model", d.reason, 0};
  if (!f.impacts_known) {
    const double budget = f.transfer == "ffat" ? 0.0 : transfer_budget(f, s);
    return {f.name, "transfer", budget > 0 || f.transfer == "ffat" ? "compute" : "skip",
            "FFAT maps (preset " + s.transfer_preset + ")" +
                (f.transfer == "ffat" ? " for every mode in the band" : " within the " + fmt("%.0f", budget) + " s budget"),
            d.reason, f.transfer == "ffat" ? expected_modes(f, s) * estimate_map_seconds(f.closed) : budget / s.transfer_cost_margin};
  }
  std::vector<int> mapped = mapped_modes(f, s);
  if (mapped.empty()) return {f.name, "transfer", "skip", "the calibrated estimate for every mode", d.reason, 0};
  const double seconds = f.transfer == "auto" ? select_maps(f, s).seconds
                        : f.transfer_cost     ? f.transfer_cost(mapped).seconds
                                              : double(mapped.size()) * estimate_map_seconds(f.closed);
  return {f.name, "transfer", "compute",
          "FFAT maps (preset " + s.transfer_preset + ") for " + std::to_string(mapped.size()) + " of " +
              std::to_string(f.frequencies_hz.size()) + " modes (" + mode_list(mapped) + ")",
          d.reason, seconds};
}

std::vector<int> mapped_modes(const ObjectFacts& f, const PlannerSettings& s) {
  if (!f.impacts_known || f.from_artifacts) return {};
  if (f.force_monopole) return {};
  if (f.transfer == "ffat") {
    std::vector<int> all;
    for (int i = 0; i < int(f.frequencies_hz.size()); ++i)
      if (f.frequencies_hz[size_t(i)] >= f.band_lo_hz) all.push_back(i);
    return all;
  }
  if (f.transfer != "auto") return {};
  return select_maps(f, s).modes;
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
