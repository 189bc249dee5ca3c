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
  std::string weights_hash;       ///< FNV-1a of the source model.pt (train.json's provenance)
};

/// Copies into `model` every parameter and normalisation statistic of the finished run `run_dir` (its config.yaml
/// builds the source model on `ctx`, the dataset's grid and classes; its model.pt holds the
/// weights) whose name and shape match. `key` names the config entry in errors. InputError when
/// the folder has no config.yaml or model.pt, when they do not load, or when nothing matches.
InitFromReport init_from_run(models::OccupancyModel& model, const std::filesystem::path& run_dir,
                             const models::ModelContext& ctx, const std::string& key);

}  // namespace hocc::runner
