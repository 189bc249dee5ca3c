#include "eval/runner/ema.h"

#include <algorithm>
#include <string>

namespace hocc::runner {

WeightAverage::WeightAverage(torch::nn::Module& model, double decay) : decay_(decay) {
  torch::NoGradGuard ng;
  for (auto& p : model.parameters()) live_.push_back(p);
  for (auto& b : model.buffers()) live_.push_back(b);
  for (const auto& t : live_) avg_.push_back(t.detach().clone());
}

void WeightAverage::update(int64_t updates) {
  torch::NoGradGuard ng;
  const double d = std::min(decay_, double(1 + updates) / double(10 + updates));
  for (size_t i = 0; i < live_.size(); ++i) {
    if (avg_[i].is_floating_point()) avg_[i].mul_(d).add_(live_[i].detach(), 1.0 - d);
    else avg_[i].copy_(live_[i]);
  }
}

void WeightAverage::swap() {
  torch::NoGradGuard ng;
  for (size_t i = 0; i < live_.size(); ++i) {
    torch::Tensor keep = live_[i].detach().clone();
    live_[i].copy_(avg_[i]);
    avg_[i] = keep;
  }
}

void WeightAverage::save(torch::serialize::OutputArchive& a) const {
  for (size_t i = 0; i < avg_.size(); ++i) a.write("t" + std::to_string(i), avg_[i], /*is_buffer=*/true);
}

void WeightAverage::load(torch::serialize::InputArchive& a) {
  torch::NoGradGuard ng;
  for (size_t i = 0; i < avg_.size(); ++i) {
    torch::Tensor t;
    a.read("t" + std::to_string(i), t, /*is_buffer=*/true);
    avg_[i].copy_(t);
  }
}

}  // namespace hocc::runner
