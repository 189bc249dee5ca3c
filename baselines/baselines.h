// The baselines library's entry point: the comparison networks of the report and the non-learned
// reference predictors, added to the model registry (models/model.h) by one call.
#pragma once

namespace hocc::baselines {

/// Registers bevdet, bevfusion, prior and lidar_sweep; idempotent and thread-safe. The runners
/// call it before they build a model from a config.
void register_baselines();

}  // namespace hocc::baselines
