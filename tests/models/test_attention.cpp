// Deformable attention core against a scalar bilinear reference; the spatial cross-attention's
// initialisation, visibility handling and gradient flow.
#include <gtest/gtest.h>

#include <cmath>

#include "models/attention.h"
#include "test_util.h"

namespace hocc::models {
namespace {

// Bilinear sample of v [D, H, W] at normalised (x, y) in [0, 1], align_corners=false, zero padding.
std::vector<double> bilinear(const torch::Tensor& v, double x, double y) {
  const int64_t D = v.size(0), H = v.size(1), W = v.size(2);
  const double px = x * W - 0.5, py = y * H - 0.5;
  const int64_t x0 = int64_t(std::floor(px)), y0 = int64_t(std::floor(py));
  std::vector<double> out(size_t(D), 0.0);
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = 0; dx <= 1; ++dx) {
      const int64_t xi = x0 + dx, yi = y0 + dy;
      if (xi < 0 || yi < 0 || xi >= W || yi >= H) continue;
      const double w = (dx ? px - x0 : 1 - (px - x0)) * (dy ? py - y0 : 1 - (py - y0));
      for (int64_t d = 0; d < D; ++d) out[size_t(d)] += w * v[d][yi][xi].item<double>();
    }
  return out;
}

TEST(MsDeformAttnCore, MatchesScalarBilinearReference) {
  torch::manual_seed(4);
  const int64_t Bv = 2, Lq = 3, M = 2, L = 2, P = 3, D = 4;
  std::vector<torch::Tensor> values{torch::randn({Bv, M, D, 5, 7}, torch::kDouble),
                                    torch::randn({Bv, M, D, 3, 4}, torch::kDouble)};
  torch::Tensor loc = torch::rand({Bv, Lq, M, L, P, 2}, torch::kDouble) * 1.2 - 0.1;  // some outside
  torch::Tensor w = torch::softmax(torch::randn({Bv, Lq, M, L * P}, torch::kDouble), 3).view({Bv, Lq, M, L, P});
  torch::Tensor out = ms_deform_attn_core(values, loc, w);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{Bv, Lq, M * D}));
  for (int64_t b = 0; b < Bv; ++b)
    for (int64_t q = 0; q < Lq; ++q)
      for (int64_t m = 0; m < M; ++m) {
        std::vector<double> ref(size_t(D), 0.0);
        for (int64_t l = 0; l < L; ++l)
          for (int64_t p = 0; p < P; ++p) {
            auto s = bilinear(values[size_t(l)][b][m], loc[b][q][m][l][p][0].item<double>(),
                              loc[b][q][m][l][p][1].item<double>());
            for (int64_t d = 0; d < D; ++d) ref[size_t(d)] += w[b][q][m][l][p].item<double>() * s[size_t(d)];
          }
        for (int64_t d = 0; d < D; ++d) EXPECT_NEAR(out[b][q][m * D + d].item<double>(), ref[size_t(d)], 1e-9);
      }
}

TEST(SpatialCrossAttention, InitialisationFollowsDeformableDetr) {
  CrossAttnConfig c;
  c.channels = 16;
  c.heads = 4;
  c.levels = 1;
  c.points_per_anchor = 2;
  c.z_anchors_m = {0.0, 0.5};
  SpatialCrossAttention sca(c, 8);
  EXPECT_EQ(sca->offsets->weight.abs().sum().item<float>(), 0.f);
  EXPECT_EQ(sca->attn->weight.abs().sum().item<float>() + sca->attn->bias.abs().sum().item<float>(), 0.f);
  torch::Tensor b = sca->offsets->bias.view({4, 1, 2, 2, 2});
  // Head 1 of 4: theta = 90 deg -> direction (0, 1); point k at distance k + 1.
  EXPECT_NEAR(b[1][0][0][0][0].item<float>(), 0.f, 1e-6);
  EXPECT_NEAR(b[1][0][0][1][1].item<float>(), 2.f, 1e-6);
  // Head 0: (1, 0); both anchors share the pattern.
  EXPECT_NEAR(b[0][0][1][0][0].item<float>(), 1.f, 1e-6);
}

TEST(SpatialCrossAttention, OnlyVisibleCellsReceiveCameraFeaturesAndGradientsFlow) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  // Two cameras looking forward and left: cells behind the robot are seen by none.
  cams.push_back(testing::make_camera(CameraModel::Type::kRational, 64, 48));
  cams.push_back(testing::make_camera(CameraModel::Type::kKannalaBrandt, 64, 48));
  T.push_back(testing::ring_extrinsic(0.0));
  T.push_back(testing::ring_extrinsic(M_PI / 2));
  BevGrid g{-3.2, -3.2, 0.4, 16, 16};
  CrossAttnConfig c;
  c.channels = 16;
  c.heads = 4;
  c.levels = 2;
  c.z_anchors_m = {-0.5, 0.0, 0.5};
  c.dropout = 0.0;
  SpatialCrossAttention sca(c, 8);
  // Make the output depend on the query through offsets and weights (zero at the DETR init).
  torch::manual_seed(0);
  {
    torch::NoGradGuard ng;
    sca->offsets->weight.normal_(0, 0.05);
    sca->attn->weight.normal_(0, 0.05);
  }
  const int64_t B = 2, N = 2;
  torch::Tensor Tt = torch::zeros({B, N, 4, 4}, torch::kDouble);
  for (int64_t n = 0; n < N; ++n) {
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = T[size_t(n)].matrix();
    for (int64_t b = 0; b < B; ++b) Tt[b][n].copy_(torch::from_blob(m.data(), {4, 4}, torch::kDouble));
  }
  torch::Tensor ref = sca->anchors(g).unsqueeze(0).expand({B, -1, 3});
  ASSERT_EQ(ref.size(1), 16 * 16 * 3);
  CameraProjection pr = project_to_cameras(ref, cams, Tt, {}, 64, 48, ProjectionMode::kDistortionAware);
  torch::Tensor q = torch::randn({B, 16, 16, 16}, torch::requires_grad());
  torch::Tensor f0 = torch::randn({B * N, 8, 12, 16}, torch::requires_grad());
  torch::Tensor f1 = torch::randn({B * N, 8, 6, 8}, torch::requires_grad());
  torch::Tensor out = sca->forward(q, {f0, f1}, pr, N);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{B, 16, 16, 16}));
  torch::Tensor seen = pr.valid.view({B, N, 16 * 16, 3}).any(3).any(1).view({B, 16, 16});
  ASSERT_GT(seen.sum().item<int64_t>(), 20);
  ASSERT_GT((~seen).sum().item<int64_t>(), 20);
  torch::Tensor mag = out.abs().sum(1);
  EXPECT_EQ(mag.masked_select(~seen).sum().item<float>(), 0.f);
  EXPECT_GT(mag.masked_select(seen).min().item<float>(), 0.f);
  // Cell (0, 0) is at (-3, -3): behind-right, no camera sees it.
  EXPECT_FALSE(seen[0][0][0].item<bool>());
  out.square().sum().backward();
  EXPECT_GT(f0.grad().abs().sum().item<float>(), 0.f);
  EXPECT_GT(f1.grad().abs().sum().item<float>(), 0.f);
  EXPECT_GT(q.grad().abs().sum().item<float>(), 0.f);  // through offsets and attention weights
  EXPECT_GT(sca->offsets->weight.grad().abs().sum().item<float>(), 0.f);
  // Camera features of sample 1 do not leak into sample 0.
  f0.grad().zero_();
  sca->forward(q, {f0, f1}, pr, N)[0].sum().backward();
  EXPECT_EQ(f0.grad().slice(0, 2, 4).abs().sum().item<float>(), 0.f);
  EXPECT_GT(f0.grad().slice(0, 0, 2).abs().sum().item<float>(), 0.f);
}

}  // namespace
}  // namespace hocc::models
