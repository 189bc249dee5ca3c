// The weight average of train.ema_decay: its update rule with warm-up, swap, and checkpoint round trip.
#include <gtest/gtest.h>

#include <sstream>

#include "eval/runner/ema.h"

namespace hocc::runner {
namespace {

TEST(WeightAverage, AveragesWithWarmupSwapsAndRoundTrips) {
  torch::nn::Linear lin(2, 1);
  torch::nn::BatchNorm1d bn(1);
  auto m = std::make_shared<torch::nn::Sequential>(lin, bn);
  {
    torch::NoGradGuard ng;
    lin->weight.fill_(1.0f);
  }
  WeightAverage avg(**m, 0.5);
  {
    torch::NoGradGuard ng;
    lin->weight.fill_(3.0f);
  }
  avg.update(1);  // d = min(0.5, 2 / 11) = 2 / 11: 1 * 2/11 + 3 * 9/11
  const float want = float(2.0 / 11.0 + 3.0 * 9.0 / 11.0);
  avg.swap();
  EXPECT_NEAR(lin->weight[0][0].item<float>(), want, 1e-6);
  avg.swap();
  EXPECT_EQ(lin->weight[0][0].item<float>(), 3.0f);
  {
    torch::NoGradGuard ng;
    lin->weight.fill_(5.0f);
  }
  avg.update(100);  // d = 0.5
  const float want2 = 0.5f * want + 0.5f * 5.0f;
  // The integer buffer (num_batches_tracked) is copied, not averaged.
  {
    torch::NoGradGuard ng;
    bn->num_batches_tracked.fill_(7);
  }
  avg.update(101);
  const float want3 = 0.5f * want2 + 0.5f * 5.0f;
  torch::serialize::OutputArchive out;
  avg.save(out);
  std::ostringstream bytes;
  out.save_to(bytes);
  WeightAverage back(**m, 0.5);
  torch::serialize::InputArchive in;
  std::istringstream is(bytes.str());
  in.load_from(is);
  back.load(in);
  back.swap();
  EXPECT_NEAR(lin->weight[0][0].item<float>(), want3, 1e-6);
  EXPECT_EQ(bn->num_batches_tracked.item<int64_t>(), 7);
}

}  // namespace
}  // namespace hocc::runner
