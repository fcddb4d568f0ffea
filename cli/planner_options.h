#pragma once
// The planner's settings on the command line, shared by `shellsound synth` and `shellsound plan`.
#include <CLI/CLI.hpp>

#include "synthesis/synth.h"

namespace shellsound {

// --cache, --mode-cap, --nonlinear-threshold, --transfer-budget, --transfer-preset,
// --derivative-sources, --cubature-points.
void add_planner_options(CLI::App* cmd, SynthOptions& o);

}  // namespace shellsound
