#include "eval/runner/run_model.h"

#include <torch/torch.h>

#include <cstdio>

#include "baselines/baselines.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/config_base.h"
#include "core/error.h"
#include "core/hash.h"
#include "models/losses.h"

namespace fs = std::filesystem;

namespace hocc::runner {

RunModel load_run_model(const fs::path& run_dir, const models::ModelContext& ctx, RunWeights which,
                        const std::string& key) {
  const std::string where = key.empty() ? run_dir.string() : key;
  const std::string what = key.empty() ? std::string("is") : "'" + run_dir.string() + "' is";
  const fs::path cfg = run_dir / "config.yaml";
  if (!fs::exists(cfg))
    throw InputError(where_what(where, what + " not a training run (no config.yaml; run `hocc train` first)"));
  const ConfigNode root = ConfigNode::parse(resolve_config_text(cfg), cfg.string());
  baselines::register_baselines();
  RunModel r;
  r.model = models::create_model(root, ctx);
  // The sections other than the network belong to the runners; read (and so accept) them here.
  if (root.has("loss")) models::LossConfig::from_config(root.child("loss"));
  if (root.has("train")) r.train = TrainSettings::from_config(root.child("train"));
  root.get<int64_t>("seed", 0);
  root.finish();
  if (which == RunWeights::kNone) return r;

  r.weights = run_dir / "model.pt";
  const bool checkpoint = !fs::exists(r.weights);
  if (checkpoint) {
    if (which == RunWeights::kModel)
      throw InputError(where_what(where, what + " not a finished training run (no model.pt)"));
    r.weights = run_dir / "checkpoint.pt";
    if (!fs::exists(r.weights))
      throw InputError(where_what(
          where, what + " a run that has neither model.pt nor checkpoint.pt (training did not get to its first "
                        "checkpoint)"));
    std::fprintf(stderr, "hocc: %s has no model.pt (training unfinished); using checkpoint.pt\n", run_dir.c_str());
  }
  // Read once and loaded from that buffer (no stream copy): the hash names exactly the bytes that
  // were loaded.
  const std::string bytes = read_file(r.weights);
  r.weights_hash = fnv1a_hex(bytes);
  try {
    torch::serialize::InputArchive a;
    a.load_from(bytes.data(), bytes.size());
    if (checkpoint) {
      torch::serialize::InputArchive am;
      a.read("model", am);
      r.model->load(am);
    } else {
      r.model->load(a);
    }
  } catch (const c10::Error& e) {
    throw InputError(
        where_what(r.weights.string(),
                   std::string("cannot be loaded into the model of its config.yaml: ") + e.what_without_backtrace()));
  }
  return r;
}

}  // namespace hocc::runner
