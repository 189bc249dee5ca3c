// The camera-aware depth net (CM_DepthNet): the camera vector's 27 entries, output shapes and the
// softmax, the SE gates driven by the camera vector, ASPP keeping the spatial size, gradients to
// every parameter and the parameter count of the paper configuration.
#include <gtest/gtest.h>

#include "baselines/depth_net.h"
#include "models/geometry.h"
#include "models/test_util.h"

namespace hocc::baselines {
namespace {

DepthNetConfig small_cfg() {
  DepthNetConfig c;
  c.cm = true;
  c.mid_channels = 16;
  c.aspp_mid_channels = 8;
  return c;
}

// 3 images: features [3, 12, 6, 8] and a camera vector with the scale of real ones (pixels, metres).
struct Inputs {
  torch::Tensor x, cam;
};
Inputs inputs() {
  torch::manual_seed(5);
  Inputs in{torch::randn({3, 12, 6, 8}), torch::randn({3, kCameraVectorSize})};
  in.cam.slice(1, 0, 4).mul_(50).add_(100);
  return in;
}

TEST(CameraVector, IntrinsicsOfTheInputImageAugmentationsAndExtrinsics) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(2, 320, 240, &cams, &T);
  models::FrameBatch b;
  b.cameras = cams;
  b.T_world_from_ego = torch::eye(4, torch::kDouble).unsqueeze(0).repeat({2, 1, 1});  // B = 2
  b.T_ego_from_cam = torch::zeros({2, 2, 4, 4}, torch::kDouble);
  for (int bi = 0; bi < 2; ++bi)
    for (int n = 0; n < 2; ++n)
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) b.T_ego_from_cam[bi][n][i][j] = T[size_t(n)].matrix()(i, j);
  const int64_t W = 64, H = 48;
  torch::Tensor v = camera_vector(b, W, H);
  ASSERT_EQ(v.sizes(), (std::vector<int64_t>{4, kCameraVectorSize}));
  const CameraModel& c = cams[1];
  const double sx = double(W) / c.width, sy = double(H) / c.height;
  const torch::Tensor r = v[1].to(torch::kDouble);  // sample 0, camera 1
  EXPECT_NEAR(r[0].item<double>(), sx * c.fx, 1e-4);
  EXPECT_NEAR(r[1].item<double>(), sy * c.fy, 1e-4);
  EXPECT_NEAR(r[2].item<double>(), sx * (c.cx + 0.5) - 0.5, 1e-4);
  EXPECT_NEAR(r[3].item<double>(), sy * (c.cy + 0.5) - 0.5, 1e-4);
  const std::vector<double> identity_terms{1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1};  // image aug, then BEV aug
  for (size_t k = 0; k < identity_terms.size(); ++k)
    EXPECT_NEAR(r[int64_t(4 + k)].item<double>(), identity_terms[k], 1e-6) << k;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(r[15 + 4 * i + j].item<double>(), T[1].matrix()(i, j), 1e-6) << i << j;
  // A crop (shift by (-5, -3) input pixels after the resize) and a BEV rotation of sample 1.
  b.img_aug = torch::zeros({2, 2, 3, 3}, torch::kDouble);
  for (int bi = 0; bi < 2; ++bi)
    for (int n = 0; n < 2; ++n) b.img_aug[bi][n].copy_(models::resize_aug(cams[size_t(n)], W, H));
  b.img_aug[1][1][0][2] -= 5.0;
  b.img_aug[1][1][1][2] -= 3.0;
  b.lidar_aug = torch::eye(4, torch::kDouble).unsqueeze(0).repeat({2, 1, 1});
  b.lidar_aug[1][0][0] = b.lidar_aug[1][1][1] = 0.0;
  b.lidar_aug[1][0][1] = -1.0;
  b.lidar_aug[1][1][0] = 1.0;
  v = camera_vector(b, W, H);
  EXPECT_NEAR((v[1] - r.to(torch::kFloat)).abs().max().item<double>(), 0.0, 1e-6);  // the plain resize, sample 0
  const std::vector<double> want{1, 0, -5, 0, 1, -3, 0, -1, 1, 0, 1};
  for (size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(v[3][int64_t(4 + k)].item<double>(), want[k], 1e-5) << k;
  EXPECT_NEAR(v[3][0].item<double>(), sx * c.fx, 1e-4);  // intrinsics stay those of the plain resize
}

TEST(CmDepthNet, ShapesAndDepthSoftmax) {
  CmDepthNet net(12, 10, 6, small_cfg());
  net->eval();
  const Inputs in = inputs();
  CmDepthNetImpl::Output o = net->forward(in.x, in.cam);
  EXPECT_EQ(o.depth.sizes(), (std::vector<int64_t>{3, 10, 6, 8}));
  EXPECT_EQ(o.context.sizes(), (std::vector<int64_t>{3, 6, 6, 8}));
  EXPECT_NEAR((o.depth.sum(1) - 1).abs().max().item<double>(), 0.0, 1e-5);
  EXPECT_GE(o.depth.min().item<double>(), 0.0);
  // Without ASPP and BasicBlocks the shapes are the same.
  DepthNetConfig bare = small_cfg();
  bare.aspp = false;
  bare.blocks = 0;
  CmDepthNet b(12, 10, 6, bare);
  b->eval();
  EXPECT_EQ(b->forward(in.x, in.cam).depth.sizes(), o.depth.sizes());
  EXPECT_LT(models::count_parameters(*b), models::count_parameters(*net));
}

TEST(CmDepthNet, TheCameraVectorDrivesTheSeGates) {
  CmDepthNet net(12, 10, 6, small_cfg());
  net->eval();  // BN1d with its running statistics: each image's vector acts on its own outputs
  torch::NoGradGuard ng;
  const Inputs in = inputs();
  const CmDepthNetImpl::Output o = net->forward(in.x, in.cam);
  torch::Tensor cam2 = in.cam.clone();
  cam2[0][0] += 40.0;  // fx of image 0
  const CmDepthNetImpl::Output o2 = net->forward(in.x, cam2);
  EXPECT_GT((o2.depth[0] - o.depth[0]).abs().max().item<double>(), 1e-6);
  EXPECT_GT((o2.context[0] - o.context[0]).abs().max().item<double>(), 1e-6);
  EXPECT_NEAR((o2.depth.slice(0, 1) - o.depth.slice(0, 1)).abs().max().item<double>(), 0.0, 1e-7);
  // The SE's last layer zeroed: the gate is sigmoid(0) = 0.5 whatever the camera, and the context
  // is context_conv(0.5 reduce_conv(x)).
  net->context_se->expand->weight.zero_();
  net->context_se->expand->bias.zero_();
  const torch::Tensor m = net->bn->forward(in.cam);
  EXPECT_EQ((net->context_se->gate(m) - 0.5).abs().max().item<double>(), 0.0);
  const torch::Tensor half = net->context_conv->forward(0.5 * net->reduce_conv->forward(in.x));
  EXPECT_NEAR((net->forward(in.x, in.cam).context - half).abs().max().item<double>(), 0.0, 1e-5);
  const CmDepthNetImpl::Output g = net->forward(in.x, in.cam), g2 = net->forward(in.x, cam2);
  EXPECT_NEAR((g2.context - g.context).abs().max().item<double>(), 0.0, 1e-7);
  EXPECT_GT((g2.depth[0] - g.depth[0]).abs().max().item<double>(), 1e-6);  // depth_se still sees the camera
}

TEST(CmDepthNet, AsppKeepsTheSpatialSize) {
  Aspp aspp(12, 5);
  aspp->eval();
  for (auto hw : {std::pair<int64_t, int64_t>{6, 8}, {3, 25}, {1, 1}}) {
    const torch::Tensor y = aspp->forward(torch::randn({2, 12, hw.first, hw.second}));
    EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 12, hw.first, hw.second}));
  }
  ASSERT_EQ(aspp->branches.size(), 5u);
  EXPECT_EQ(aspp->branches[3]->conv->options.dilation()->at(0), 18);
  EXPECT_EQ(aspp->project->conv->weight.size(1), 25);  // 5 branches x aspp_mid
}

TEST(CmDepthNet, GradientsReachEveryParameter) {
  CmDepthNet net(12, 10, 6, small_cfg());
  net->train();
  const Inputs in = inputs();
  const CmDepthNetImpl::Output o = net->forward(in.x, in.cam);
  // Random weights: the plain sum of a softmax is constant.
  (o.depth * torch::randn_like(o.depth)).sum().add((o.context * torch::randn_like(o.context)).sum()).backward();
  int n = 0;
  for (const auto& kv : net->named_parameters()) {
    ASSERT_TRUE(kv.value().grad().defined()) << kv.key();
    EXPECT_GT(kv.value().grad().abs().sum().item<double>(), 0) << kv.key();
    ++n;
  }
  EXPECT_GT(n, 40);
}

// The report's BEVDet configuration (models.md 13.4: mid 512, 3 BasicBlocks, ASPP 512, D 56 + ctx 64
// from the 256-channel FPN): 25,927,854 parameters against the spec's 25.93 M (-0.01 %; the 512
// fewer than the reference are reduce_conv's bias before its BN). FB-OCC's ctx 80: 25,936,062
// against 25.94 M (-0.02 %).
TEST(CmDepthNet, PaperConfigurationParameterCount) {
  DepthNetConfig cfg;
  cfg.cm = true;
  EXPECT_EQ(models::count_parameters(*CmDepthNet(256, 56, 64, cfg)), 25927854);
  EXPECT_EQ(models::count_parameters(*CmDepthNet(256, 56, 80, cfg)), 25936062);
}

}  // namespace
}  // namespace hocc::baselines
