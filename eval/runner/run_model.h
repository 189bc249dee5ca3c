// The model of a training run rebuilt from its folder alone (config.yaml + model.pt, or the
// checkpoint of an unfinished run). `hocc predict`, train.init_from and the tests load runs through
// this one path, so a run that one of them accepts, all of them do.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "eval/runner/runner.h"
#include "models/model.h"

namespace hocc::runner {

/// Which weights load_run_model reads into the rebuilt model.
enum class RunWeights {
  kModel,              ///< model.pt of a finished run
  kModelOrCheckpoint,  ///< model.pt, else the model of checkpoint.pt (said on stderr)
  kNone,               ///< none: the model keeps its initialisation (e.g. a TorchScript file stands in)
};

struct RunModel {
  std::shared_ptr<models::OccupancyModel> model;
  TrainSettings train;            ///< the run's train: section (motion compensation, ...)
  std::filesystem::path weights;  ///< the file the weights came from; empty for kNone
  std::string weights_hash;       ///< FNV-1a of that file's bytes as loaded; empty for kNone
};

/// Builds the model of the run in `run_dir` from its config.yaml on `ctx` (the dataset's grid and
/// classes) and loads `which` weights. InputError, located at `key` (a config entry; empty: the
/// run folder), when the folder has no config.yaml or lacks the weights asked for; located at the
/// weights file when they do not load into that config's model.
RunModel load_run_model(const std::filesystem::path& run_dir, const models::ModelContext& ctx, RunWeights which,
                        const std::string& key = "");

}  // namespace hocc::runner
