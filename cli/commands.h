#pragma once
// The `shellsound` subcommands, one file each (cli/command_<name>.cpp). Each registers itself on
// the app and owns its arguments (kept alive by its callback), so run_cli only lists them.
#include <CLI/CLI.hpp>

namespace shellsound {

void add_mesh_command(CLI::App& app);       // command_mesh.cpp: generated surface meshes
void add_modes_command(CLI::App& app);      // command_modes.cpp: modal analysis, shells and solids
void add_demo_command(CLI::App& app);       // command_demo.cpp: the main job on the default object
void add_info_command(CLI::App& app);       // command_info.cpp: any artifact against its schema
void add_transfer_command(CLI::App& app);   // command_transfer.cpp: FEM + PML -> FFAT maps
void add_ffat_eval_command(CLI::App& app);  // command_ffat_eval.cpp: maps at points
void add_cubature_command(CLI::App& app);   // command_cubature.cpp: the reduced forces' cubature
void add_synth_command(CLI::App& app);      // command_synth.cpp: a scene to sound
void add_plan_command(CLI::App& app);       // command_plan.cpp: what a scene needs, before computing
void add_validate_command(CLI::App& app);   // command_validate.cpp: the studies against exact solutions

}  // namespace shellsound
