// Losses against hand-computed values (two voxels, two classes; see each comment), ignore
// handling and gradients.
#include <gtest/gtest.h>

#include <cmath>

#include "models/losses.h"

namespace hocc::models {
namespace {

// Voxel 0: p = (0.8, 0.2), label 0 (empty); voxel 1: p = (0.4, 0.6), label 1; voxel 2 ignored.
torch::Tensor probs() { return torch::tensor({{0.8, 0.2}, {0.4, 0.6}, {0.1, 0.9}}, torch::kDouble); }
torch::Tensor labels() { return torch::tensor({0, 1, 255}, torch::kLong); }

TEST(FocalLoss, HandComputed) {
  // logits 0: p = 0.5 everywhere. Class of the label: alpha 0.25 * 0.5^2 * log 2; other class:
  // 0.75 * 0.5^2 * log 2. Sum = 0.25 log 2 per voxel; the ignored voxel does not count.
  torch::Tensor z = torch::zeros({2, 2}, torch::kDouble);
  EXPECT_NEAR(focal_loss(z, torch::tensor({0, 255}), 255).item<double>(), 0.25 * std::log(2.0), 1e-12);
  // Confident and right: z = (+4, -4), label 0: both terms use p_t = sigmoid(4).
  torch::Tensor z2 = torch::tensor({{4.0, -4.0}}, torch::kDouble);
  const double pt = 1 / (1 + std::exp(-4.0));
  const double expect = 0.25 * std::pow(1 - pt, 2) * -std::log(pt) + 0.75 * std::pow(1 - pt, 2) * -std::log(pt);
  EXPECT_NEAR(focal_loss(z2, torch::tensor({0}), 255).item<double>(), expect, 1e-12);
  // Class weights multiply per class.
  torch::Tensor w = torch::tensor({2.0, 0.0}, torch::kDouble);
  EXPECT_NEAR(focal_loss(z2, torch::tensor({0}), 255, 0.25, 2.0, w).item<double>(),
              2 * 0.25 * std::pow(1 - pt, 2) * -std::log(pt), 1e-12);
  EXPECT_EQ(focal_loss(z, torch::tensor({255, 255}), 255).item<double>(), 0.0);
}

TEST(LovaszSoftmax, HandComputed) {
  // Class 0: fg (1, 0), errors (0.2, 0.4) -> sorted (0.4 [bg], 0.2 [fg]), lovasz_grad (0.5, 0.5):
  // 0.3. Class 1: fg (0, 1), errors (0.2, 0.4) -> sorted (0.4 [fg], 0.2 [bg]), grad (1, 0): 0.4.
  EXPECT_NEAR(lovasz_softmax(probs(), labels(), 255).item<double>(), 0.35, 1e-12);
  // Perfect prediction -> 0; absent classes are skipped.
  torch::Tensor p = torch::tensor({{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}}, torch::kDouble);
  EXPECT_NEAR(lovasz_softmax(p, torch::tensor({0, 1}), 255).item<double>(), 0.0, 1e-12);
}

TEST(LovaszSoftmax, EqualsJaccardLossOnHardPredictions) {
  // On 0/1 probabilities the Lovasz extension equals 1 - IoU per class.
  torch::Tensor y = torch::tensor({0, 0, 1, 1, 1, 2});
  torch::Tensor pred = torch::tensor({0, 1, 1, 1, 2, 2});
  torch::Tensor p = torch::one_hot(pred, 3).to(torch::kDouble);
  const double iou0 = 1.0 / 2, iou1 = 2.0 / 4, iou2 = 1.0 / 2;
  EXPECT_NEAR(lovasz_softmax(p, y, 255).item<double>(), ((1 - iou0) + (1 - iou1) + (1 - iou2)) / 3, 1e-12);
}

TEST(GeoScal, HandComputedWithExplicitEmptyClass) {
  // empty = 0: p_ne = (0.2, 0.6), t_ne = (0, 1): precision 0.6 / 0.8, recall 0.6 / 1,
  // specificity 0.8 / 1.
  const double expect = -std::log(0.75) - std::log(0.6) - std::log(0.8);
  EXPECT_NEAR(geo_scal_loss(probs(), labels(), 0, 255).item<double>(), expect, 1e-12);
  // Occ3D convention (empty = last id = 1): p_ne = (0.8, 0.4), t_ne = (1, 0): precision 0.8 / 1.2,
  // recall 0.8 / 1, specificity 0.6 / 1.
  const double expect2 = -std::log(0.8 / 1.2) - std::log(0.8) - std::log(0.6);
  EXPECT_NEAR(geo_scal_loss(probs(), labels(), 1, 255).item<double>(), expect2, 1e-12);
}

TEST(SemScal, HandComputedForBothClassConventions) {
  // Class 1: t = (0, 1), p_1 = (0.2, 0.6): precision 0.6 / 0.8, recall 0.6, specificity 0.8.
  const double l1 = -std::log(0.75) - std::log(0.6) - std::log(0.8);
  // Class 0: t = (1, 0), p_0 = (0.8, 0.4): precision 0.8 / 1.2, recall 0.8, specificity 0.6.
  const double l0 = -std::log(0.8 / 1.2) - std::log(0.8) - std::log(0.6);
  EXPECT_NEAR(sem_scal_loss(probs(), labels(), {1}, 255).item<double>(), l1, 1e-12);                // FB-OCC: non-empty
  EXPECT_NEAR(sem_scal_loss(probs(), labels(), {0, 1}, 255).item<double>(), (l0 + l1) / 2, 1e-12);  // MonoScene
  EXPECT_EQ(sem_scal_loss(probs(), torch::tensor({0, 0, 255}), {1}, 255).item<double>(), 0.0);      // class absent
}

TEST(OccupancyLoss, CombinesTermsAndBackpropagates) {
  torch::manual_seed(2);
  torch::Tensor logits = torch::randn({2, 4, 3, 3, 2}, torch::requires_grad());
  torch::Tensor y = torch::randint(0, 4, {2, 3, 3, 2});
  y[0][0][0][0] = 255;
  LossConfig c;
  c.lovasz = 0.5;
  LossTerms t = occupancy_loss(logits, y, c, 0, 255);
  const double sum =
      t.focal.item<double>() + 0.5 * t.lovasz.item<double>() + t.sem_scal.item<double>() + t.geo_scal.item<double>();
  EXPECT_NEAR(t.total.item<double>(), sum, 1e-6);
  // The flattening must pair logits[b, :, i, j, k] with labels[b, i, j, k].
  torch::Tensor z = logits.detach().movedim(1, -1).reshape({-1, 4});
  EXPECT_NEAR(t.focal.item<double>(), focal_loss(z, y.reshape(-1), 255).item<double>(), 1e-6);
  t.total.backward();
  EXPECT_GT(logits.grad().abs().sum().item<float>(), 0.f);
  EXPECT_EQ(logits.grad()[0].select(1, 0).select(1, 0).select(1, 0).abs().sum().item<float>(), 0.f);  // ignored voxel
}

}  // namespace
}  // namespace hocc::models
