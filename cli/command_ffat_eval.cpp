// shellsound ffat-eval obj.ffat.h5 --points points.csv -o values.csv: FFAT maps evaluated at points.
#include <memory>
#include <string>

#include "acoustics/ffat_eval.h"
#include "cli/commands.h"

namespace shellsound {
namespace {

struct FfatEvalArgs {
  std::string ffat_path, points_path, out_path;
  int mode = -1;
};

}  // namespace

void add_ffat_eval_command(CLI::App& app) {
  auto args = std::make_shared<FfatEvalArgs>();
  FfatEvalArgs& e = *args;
  auto* cmd = app.add_subcommand("ffat-eval", "Evaluate FFAT maps at points: x,y,z rows (m) -> x,y,z,mode,re,im,abs");
  cmd->add_option("ffat", e.ffat_path, "FFAT maps (*.ffat.h5)")->required();
  cmd->add_option("--points", e.points_path, "CSV with header and x,y,z rows (metres)")->required();
  cmd->add_option("--mode", e.mode, "one mode index (default: all)");
  cmd->add_option("-o,--output", e.out_path, "output CSV")->required();
  cmd->callback([args]() { acoustics::ffat_eval_csv(args->ffat_path, args->points_path, args->mode, args->out_path); });
}

}  // namespace shellsound
