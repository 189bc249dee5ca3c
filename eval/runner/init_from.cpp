#include "eval/runner/init_from.h"

#include <torch/torch.h>

#include <cstring>
#include <map>
#include <set>

#include "baselines/baselines.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/hash.h"

namespace fs = std::filesystem;

namespace hocc::runner {

InitFromReport init_from_run(models::OccupancyModel& model, const fs::path& run_dir, const models::ModelContext& ctx,
                             const std::string& key) {
  const fs::path cfg = run_dir / "config.yaml", weights = run_dir / "model.pt";
  for (const fs::path& p : {cfg, weights})
    if (!fs::exists(p))
      throw InputError(where_what(
          key, "'" + run_dir.string() + "' is not a finished training run (no " + p.filename().string() + ")"));
  baselines::register_baselines();
  const ConfigNode root = ConfigNode::parse(read_file(cfg), cfg.string());
  std::shared_ptr<models::OccupancyModel> source;
  try {
    source = models::create_model(root, ctx);
    std::shared_ptr<torch::nn::Module> m = source;
    torch::load(m, weights.string());
  } catch (const c10::Error& e) {
    throw InputError(where_what(weights.string(), std::string("cannot be loaded into the model of its config.yaml: ") +
                                                      e.what_without_backtrace()));
  }
  std::map<std::string, torch::Tensor> from;
  for (const auto& p : source->named_parameters()) from[p.key()] = p.value();
  for (const auto& b : source->named_buffers()) from[b.key()] = b.value();

  InitFromReport r;
  std::set<std::string> kept;
  torch::NoGradGuard no_grad;
  auto take = [&](const std::string& name, torch::Tensor& t) {
    ++r.tensors;
    r.total_elements += t.numel();
    const auto it = from.find(name);
    if (it == from.end() || !it->second.sizes().equals(t.sizes()) || it->second.dtype() != t.dtype()) {
      kept.insert(name.substr(0, name.find('.')));
      return;
    }
    t.copy_(it->second);
    ++r.copied;
    r.elements += t.numel();
  };
  // Of the buffers only the normalisation statistics are learned; the others (depth bins, anchors)
  // are geometry that the model's own config defines.
  auto learned_buffer = [](const std::string& n) {
    for (const char* s : {".running_mean", ".running_var", ".num_batches_tracked"})
      if (n.size() > std::strlen(s) && n.compare(n.size() - std::strlen(s), std::string::npos, s) == 0) return true;
    return false;
  };
  for (auto& p : model.named_parameters()) take(p.key(), p.value());
  for (auto& b : model.named_buffers())
    if (learned_buffer(b.key())) take(b.key(), b.value());
  if (r.copied == 0)
    throw InputError(where_what(key, "no tensor of '" + run_dir.string() + "' matches the model by name and shape"));
  r.kept.assign(kept.begin(), kept.end());
  r.weights_hash = fnv1a_hex(read_file(weights));
  return r;
}

}  // namespace hocc::runner
