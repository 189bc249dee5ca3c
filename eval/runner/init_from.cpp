#include "eval/runner/init_from.h"

#include <torch/torch.h>

#include <cstring>
#include <map>
#include <set>

#include "core/error.h"
#include "eval/runner/run_model.h"

namespace fs = std::filesystem;

namespace hocc::runner {

std::shared_ptr<torch::nn::Module> model_block(torch::nn::Module& model, const std::string& name,
                                               const std::string& key) {
  std::string names;
  for (const auto& c : model.named_children()) {
    if (c.key() == name) return c.value();
    names += (names.empty() ? "" : ", ") + c.key();
  }
  throw InputError(where_what(key, "the model has no block '" + name + "' (" + names + ")"));
}

InitFromReport init_from_run(models::OccupancyModel& model, const fs::path& run_dir, const models::ModelContext& ctx,
                             const std::string& key, const std::vector<std::string>& blocks,
                             const std::string& blocks_key) {
  for (const auto& b : blocks) model_block(model, b, blocks_key);
  const std::set<std::string> wanted(blocks.begin(), blocks.end());
  const RunModel src = load_run_model(run_dir, ctx, RunWeights::kModelOrCheckpoint, key);
  const std::shared_ptr<models::OccupancyModel>& source = src.model;
  std::map<std::string, torch::Tensor> from;
  for (const auto& p : source->named_parameters()) from[p.key()] = p.value();
  for (const auto& b : source->named_buffers()) from[b.key()] = b.value();

  InitFromReport r;
  std::set<std::string> kept;
  torch::NoGradGuard no_grad;
  auto take = [&](const std::string& name, torch::Tensor& t) {
    ++r.tensors;
    r.total_elements += t.numel();
    const std::string block = name.substr(0, name.find('.'));
    const auto it = from.find(name);
    if ((!wanted.empty() && !wanted.count(block)) || it == from.end() || !it->second.sizes().equals(t.sizes()) ||
        it->second.dtype() != t.dtype()) {
      kept.insert(block);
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
  r.weights_hash = src.weights_hash;
  r.weights = src.weights;
  return r;
}

}  // namespace hocc::runner
