// train.init_from (docs/TRAINING.md): a training that starts from another run's weights instead of
// its random initialisation, e.g. a camera branch pretrained on a larger simulated set with the
// depth and image-semantic losses alone, then fine-tuned on occupancy. Tensors are matched by
// their module path and shape, so the source run may be a different model of the same family
// (another past_frames, another BEV encoder): what matches is copied, the rest keeps its
// initialisation, and the counts are reported.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "models/model.h"

namespace hocc::runner {

struct InitFromReport {
  int64_t tensors = 0;   ///< parameters and normalisation statistics of the model being trained
  int64_t copied = 0;    ///< of those, copied from the source run (same name and shape)
  int64_t elements = 0;  ///< scalars copied
  int64_t total_elements = 0;
  std::vector<std::string> kept;  ///< top-level blocks with at least one tensor not copied
  std::string weights_hash;       ///< FNV-1a of the weights file (train.json's provenance)
  std::filesystem::path weights;  ///< that file: model.pt, or checkpoint.pt of a run stopped by --max-steps
};

/// The top-level block `name` of `model` (the names `hocc model-info` lists); InputError at `key`
/// listing the model's blocks when it has none of that name.
std::shared_ptr<torch::nn::Module> model_block(torch::nn::Module& model, const std::string& name,
                                               const std::string& key);

/// Copies into `model` every parameter and normalisation statistic of the run `run_dir` (its
/// config.yaml builds the source model on `ctx`, the dataset's grid and classes; its model.pt holds
/// the weights, else the checkpoint.pt of a run that --max-steps stopped) whose name and shape
/// match and whose top-level block is in `blocks` (empty: any block). `key` and `blocks_key` name
/// the config entries in errors. InputError when the folder has no config.yaml or weights, when
/// they do not load, when a name in `blocks` is not a block of `model`, or when nothing matches.
InitFromReport init_from_run(models::OccupancyModel& model, const std::filesystem::path& run_dir,
                             const models::ModelContext& ctx, const std::string& key,
                             const std::vector<std::string>& blocks = {}, const std::string& blocks_key = "");

}  // namespace hocc::runner
