// shellsound info FILE.h5: checks an artifact against its schema and summarizes it.
#include <iostream>
#include <memory>
#include <string>

#include "cli/artifact_info.h"
#include "cli/commands.h"

namespace shellsound {

void add_info_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("info", "Check an artifact (*.h5) against its schema and summarize it");
  cmd->add_option("file", *path, "artifact file")->required();
  cmd->callback([path]() { std::cout << describe_artifact(*path); });
}

}  // namespace shellsound
