#pragma once
// Subcommands that live in their own cli_*.cpp files. Each owns its arguments (captured by the
// callback), so run_cli only has to register it.
#include <CLI/CLI.hpp>

namespace shellsound {
void add_cubature_command(CLI::App& app);  // cli_cubature.cpp
void add_synth_command(CLI::App& app);     // cli_synth.cpp
}  // namespace shellsound
