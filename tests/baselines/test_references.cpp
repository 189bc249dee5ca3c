// The non-learned reference predictors: what they count and what they predict.
#include <gtest/gtest.h>

#include "baselines/baselines.h"
#include "baselines/references.h"
#include "core/config.h"

namespace hocc::baselines {
namespace {

models::ModelContext ctx4() {
  models::ModelContext c;
  c.grid = GridSpec::from_range(Eigen::Vector3d(-1, -1, -0.5), Eigen::Vector3d(1, 1, 0.5), 0.5);  // 4 x 4 x 2
  c.num_classes = 4;
  return c;
}

std::shared_ptr<models::OccupancyModel> make(const std::string& name) {
  register_baselines();
  return models::create_model(ConfigNode::parse("model: " + name + "\nnetwork: {}\n", "ref.yaml"), ctx4());
}

models::FrameBatch points_batch(const torch::Tensor& pts) {
  models::FrameBatch b;
  b.points = {pts};
  b.T_ego_from_cam = torch::zeros({1, 0, 4, 4}, torch::kDouble);
  return b;
}

TEST(References, PriorPredictsEachVoxelsMajorityLabel) {
  auto m = make("prior");
  EXPECT_FALSE(m->learned());
  EXPECT_EQ(m->output_stride(), 1);
  torch::Tensor a = torch::zeros({1, 4, 4, 2}, torch::kLong), b = a.clone(), c = a.clone();
  a[0][1][1][0] = 2;
  b[0][1][1][0] = 2;
  c[0][1][1][0] = 3;
  a[0][2][2][1] = 255;  // ignore: never counted
  b[0][2][2][1] = 255;
  c[0][2][2][1] = 255;
  a[0][3][0][0] = 1;
  b[0][3][0][0] = 255;
  c[0][3][0][0] = 255;
  const models::FrameBatch none = points_batch(torch::zeros({0, 4}));
  for (const auto& t : {a, b, c}) m->observe(none, t);
  m->finish_fit();
  torch::Tensor pred = m->forward(none).logits.argmax(1)[0];
  EXPECT_EQ(pred[1][1][0].item<int64_t>(), 2);
  EXPECT_EQ(pred[3][0][0].item<int64_t>(), 1);  // seen once, as class 1
  EXPECT_EQ(pred[2][2][1].item<int64_t>(), 0);  // never seen: free
  EXPECT_EQ(pred.sum().item<int64_t>(), 3);
}

TEST(References, LidarSweepLabelsHitVoxelsWithTheirLayersClass) {
  auto m = make("lidar_sweep");
  torch::Tensor t = torch::zeros({1, 4, 4, 2}, torch::kLong);
  t.select(3, 0).fill_(1);  // floor layer: class 1
  t[0][0][0][1] = 3;        // upper layer: class 3 twice, class 2 once
  t[0][1][0][1] = 3;
  t[0][2][0][1] = 2;
  m->observe(points_batch(torch::zeros({0, 4})), t);
  m->finish_fit();
  torch::Tensor pts = torch::tensor({{-0.9f, -0.9f, -0.4f, 0.f}, {0.6f, 0.1f, 0.2f, 1.f}});
  torch::Tensor pred = m->forward(points_batch(pts)).logits.argmax(1)[0];
  EXPECT_EQ(pred[0][0][0].item<int64_t>(), 1);
  EXPECT_EQ(pred[3][2][1].item<int64_t>(), 3);
  EXPECT_EQ((pred != 0).sum().item<int64_t>(), 2);  // every other voxel free
}

TEST(References, FittedStateRoundTripsThroughTorchSave) {
  auto m = make("prior");
  torch::Tensor t = torch::zeros({1, 4, 4, 2}, torch::kLong);
  t[0][0][1][1] = 2;
  m->observe(points_batch(torch::zeros({0, 4})), t);
  m->finish_fit();
  std::stringstream s;
  torch::save(std::static_pointer_cast<torch::nn::Module>(m), s);
  auto m2 = make("prior");
  auto base = std::static_pointer_cast<torch::nn::Module>(m2);
  torch::load(base, s);
  EXPECT_EQ(m2->forward(points_batch(torch::zeros({0, 4}))).logits.argmax(1)[0][0][1][1].item<int64_t>(), 2);
}

}  // namespace
}  // namespace hocc::baselines
