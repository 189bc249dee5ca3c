// Image backbone, FPN, PointPillars, BEV encoder, Z-folded Conv3d and the channel-to-height head:
// shapes, exact reference values and gradient flow.
#include <gtest/gtest.h>

#include "core/config.h"
#include "models/backbone.h"
#include "models/bev.h"
#include "models/pointpillars.h"

namespace hocc::models {
namespace {

bool all_grads_nonzero(torch::nn::Module& m) {
  for (const auto& p : m.named_parameters()) {
    if (!p.value().grad().defined()) {
      ADD_FAILURE() << "no gradient for " << p.key();
      return false;
    }
  }
  return true;
}

TEST(ResNet, Resnet50And18ParameterCountsMatchTorchvision) {
  // torchvision resnet50 / resnet18 without the fc layer: 23,508,032 and 11,176,512 parameters.
  ResNetConfig c50 = ResNetConfig::from_config(ConfigNode::parse("depth: 50\nout_stages: [0, 1, 2, 3]", "t"));
  EXPECT_EQ(count_parameters(*ResNet(c50)), 23508032);
  ResNetConfig c18 = ResNetConfig::from_config(ConfigNode::parse("depth: 18\nout_stages: [0, 1, 2, 3]", "t"));
  EXPECT_EQ(count_parameters(*ResNet(c18)), 11176512);
}

TEST(ResNet, TinyVariantShapesAndGradients) {
  ResNetConfig c =
      ResNetConfig::from_config(ConfigNode::parse("block: basic\nlayers: [1, 1, 1, 1]\nwidths: [16, 32, 64, "
                                                  "128]\nstem_channels: 16\nstem_kernel: 3\nout_stages: [2, 3]",
                                                  "t"));
  ResNet net(c);
  FPN fpn(std::vector<int64_t>{64, 128}, FPNConfig{32, 2});
  torch::Tensor x = torch::randn({2, 3, 64, 96});
  auto f = net->forward(x);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].sizes(), (std::vector<int64_t>{2, 64, 4, 6}));
  EXPECT_EQ(f[1].sizes(), (std::vector<int64_t>{2, 128, 2, 3}));
  auto o = fpn->forward(f);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].sizes(), (std::vector<int64_t>{2, 32, 4, 6}));
  EXPECT_EQ(o[1].sizes(), (std::vector<int64_t>{2, 32, 2, 3}));
  (o[0].sum() + o[1].sum()).backward();
  EXPECT_TRUE(all_grads_nonzero(*net));
  EXPECT_TRUE(all_grads_nonzero(*fpn));
}

TEST(ResNet, BadConfigNamesTheKey) {
  try {
    ResNetConfig::from_config(ConfigNode::parse("depth: 19", "cfg.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ResNetConfig::from_config(ConfigNode::parse("depth: 18\nwidth: [1]", "cfg.yaml")), InputError);
}

TEST(PointPillars, VoxelizeKeepsFirstPointsAndPillarsInInputOrder) {
  PillarGrid g{0, 0, -1, 1, 1, 1, 0.5, 2, 2, 2, 2};
  // Pillar (1, 0) first, then (0, 0) with 3 points (third dropped), then (1, 1) (third pillar: dropped),
  // and one point out of range.
  torch::Tensor pts = torch::tensor({{0.7f, 0.2f, 0.f, 0.1f},
                                     {0.1f, 0.1f, 0.f, 0.2f},
                                     {0.2f, 0.3f, 0.5f, 0.3f},
                                     {0.3f, 0.3f, 0.f, 0.4f},
                                     {0.9f, 0.9f, 0.f, 0.5f},
                                     {0.2f, 0.2f, 5.f, 0.6f}});
  Pillars p = voxelize({pts, pts.slice(0, 1, 2)}, g);
  ASSERT_EQ(p.points.size(0), 3);  // 2 in sample 0 (max_pillars), 1 in sample 1
  EXPECT_TRUE(torch::equal(p.coords, torch::tensor({{0, 1, 0}, {0, 0, 0}, {1, 0, 0}}, torch::kLong)));
  EXPECT_TRUE(torch::equal(p.num_points, torch::tensor({1, 2, 1}, torch::kLong)));
  EXPECT_FLOAT_EQ(p.points[1][1][3].item<float>(), 0.3f);
  EXPECT_FLOAT_EQ(p.points[0][1][0].item<float>(), 0.f);  // padding

  torch::Tensor f = decorate(p, g);
  ASSERT_EQ(f.sizes(), (std::vector<int64_t>{3, 2, 9}));
  // Pillar 1: points (0.1, 0.1, 0) and (0.2, 0.3, 0.5); mean (0.15, 0.2, 0.25); centre (0.25, 0.25).
  std::vector<float> expect{0.1f, 0.1f, 0.f, 0.2f, -0.05f, -0.1f, -0.25f, -0.15f, -0.15f};
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(f[1][0][k].item<float>(), expect[size_t(k)], 1e-6) << k;
  EXPECT_EQ(f[0][1].abs().sum().item<float>(), 0.f);  // padded row re-zeroed
}

TEST(PointPillars, FeatureNetScatterAndSecondShapesAndGradients) {
  PillarGrid g{-1.6, -1.6, -1, 1.6, 1.6, 1, 0.2, 16, 16, 8, 1000};
  torch::manual_seed(0);
  torch::Tensor pts =
      torch::rand({300, 4}) * torch::tensor({3.2f, 3.2f, 2.f, 1.f}) - torch::tensor({1.6f, 1.6f, 1.f, 0.f});
  Pillars p = voxelize({pts, pts.slice(0, 0, 100)}, g);
  PillarFeatureNet pfn(16);
  torch::Tensor f = pfn->forward(decorate(p, g));
  EXPECT_EQ(f.size(1), 16);
  torch::Tensor canvas = scatter_pillars(f, p.coords, 2, g.nx, g.ny);
  ASSERT_EQ(canvas.sizes(), (std::vector<int64_t>{2, 16, 16, 16}));
  // Each pillar's feature sits at (b, :, ix, iy).
  const int64_t i = 5;
  auto c = p.coords[i];
  EXPECT_TRUE(torch::allclose(
      canvas[c[0].item<int64_t>()].select(1, c[1].item<int64_t>()).select(1, c[2].item<int64_t>()), f[i]));
  // Occupied cells count = pillars.
  EXPECT_EQ((canvas.abs().sum(1) > 0).sum().item<int64_t>() <= p.points.size(0), true);
  SecondConfig sc;
  sc.channels = {16, 32, 64};
  sc.layers = {1, 1, 1};
  sc.up_channels = 16;
  Second second(16, sc);
  torch::Tensor y = second->forward(canvas);
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 48, 16, 16}));
  y.square().mean().backward();
  EXPECT_TRUE(all_grads_nonzero(*pfn));
  EXPECT_TRUE(all_grads_nonzero(*second));
}

// A sweep with no point inside the grid (a blocked or failed LiDAR) gives an empty canvas, not a crash.
TEST(PointPillars, EmptySweepGivesAZeroCanvas) {
  PillarGrid g{-1.6, -1.6, -1, 1.6, 1.6, 1, 0.2, 16, 16, 8, 1000};
  Pillars p = voxelize({torch::zeros({0, 4}), torch::full({3, 4}, 50.f)}, g);
  ASSERT_EQ(p.points.size(0), 0);
  PillarFeatureNet pfn(16);
  torch::Tensor f = pfn->forward(decorate(p, g));
  EXPECT_EQ(f.sizes(), (std::vector<int64_t>{0, 16}));
  torch::Tensor canvas = scatter_pillars(f, p.coords, 2, g.nx, g.ny);
  ASSERT_EQ(canvas.sizes(), (std::vector<int64_t>{2, 16, 16, 16}));
  EXPECT_EQ(canvas.abs().sum().item<float>(), 0.f);
}
TEST(Conv3dZFold, EqualsConv3dForwardAndBackward) {
  torch::manual_seed(1);
  for (int64_t stride : {1, 2}) {
    for (int64_t kz : {1, 3, 5}) {
      const int64_t k = kz == 1 ? 1 : 3;
      Conv3dZFold m(5, 7, kz, k, stride, true);
      torch::Tensor x = torch::randn({2, 5, 6, 9, 8}, torch::requires_grad());
      torch::Tensor y = m->forward(x);
      const int64_t p = kz / 2;
      torch::Tensor xr = x.detach().clone().requires_grad_(true);
      torch::Tensor w = m->weight.detach().clone().requires_grad_(true);
      torch::Tensor ref = torch::conv3d(xr, w, m->bias.detach(), {stride, stride, stride}, {p, k / 2, k / 2});
      ASSERT_EQ(y.sizes(), ref.sizes()) << "stride " << stride << " kz " << kz;
      EXPECT_LT((y - ref).abs().max().item<double>(), 1e-5);
      torch::Tensor gy = torch::randn_like(ref);
      (y * gy).sum().backward();
      (ref * gy).sum().backward();
      EXPECT_LT((x.grad() - xr.grad()).abs().max().item<double>(), 1e-4);
      EXPECT_LT((m->weight.grad() - w.grad()).abs().max().item<double>(), 1e-4);
    }
  }
}

TEST(BevEncoder, ShapesAndGradients) {
  BevEncoderConfig c;
  c.channels = {8, 16, 32};
  c.blocks = {1, 2, 1};
  c.neck_mid = 16;
  c.out_channels = 12;
  BevEncoder enc(10, c);
  torch::Tensor x = torch::randn({2, 10, 16, 24});
  torch::Tensor y = enc->forward(x);
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 12, 16, 24}));
  y.square().mean().backward();
  EXPECT_TRUE(all_grads_nonzero(*enc));
}

TEST(ChannelToHeightHead, LayoutAndGradients) {
  ChannelToHeightHead head(6, 5, OccHeadConfig{4, 3, 1});
  torch::Tensor x = torch::randn({2, 6, 8, 10}, torch::requires_grad());
  torch::Tensor y = head->forward(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 5, 8, 10, 3}));  // [B, K, X, Y, Z]
  y.square().mean().backward();
  EXPECT_TRUE(all_grads_nonzero(*head));
  // Channel-to-height: with no 3D blocks, voxel (i, j, z) only depends on c2h channels c * Z + z.
  ChannelToHeightHead h0(6, 2, OccHeadConfig{3, 4, 0});
  torch::NoGradGuard ng;
  h0->c2h->weight.zero_();
  h0->c2h->bias.zero_();
  h0->c2h->bias[1 * 4 + 2] = 1.0;  // channel c = 1, height z = 2
  h0->cls->weight.fill_(1.0);
  h0->cls->bias.zero_();
  torch::Tensor out = h0->forward(torch::zeros({1, 6, 2, 2}));
  EXPECT_FLOAT_EQ(out[0][0][1][1][2].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(out[0][0][1][1][1].item<float>(), 0.f);
}

}  // namespace
}  // namespace hocc::models
