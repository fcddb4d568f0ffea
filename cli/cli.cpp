// The `shellsound` command line: registers the subcommands (cli/commands.h, one file each) and
// turns the project's errors into exit codes and messages that name the fix.
#include "cli/cli.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "common/error.h"
#include "common/log.h"

namespace shellsound {

int run_cli(int argc, char** argv) {
  CLI::App app{"shellsound: the sound of struck objects from their shape and material"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("shellsound ") + SHELLSOUND_VERSION);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace | debug | info | warn | error | off")->capture_default_str();
  app.parse_complete_callback([&log_level]() { set_log_level(log_level); });

  // The order of `shellsound --help`.
  add_validate_command(app);
  add_mesh_command(app);
  add_modes_command(app);
  add_demo_command(app);
  add_info_command(app);
  add_transfer_command(app);
  add_ffat_eval_command(app);
  add_cubature_command(app);
  add_synth_command(app);
  add_plan_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n  fix: %s\n", e.problem().c_str(), e.fix().c_str());
    return 2;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "error (numerical): %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  }
  return 0;
}

}  // namespace shellsound
