#pragma once
// The `shellsound` command line: one executable, subcommands, each with --help.
namespace shellsound {
// Returns the process exit code: 0 success, 1 usage error, 2 input error, 3 numerical failure.
int run_cli(int argc, char** argv);
}  // namespace shellsound
