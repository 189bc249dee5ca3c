#include "baselines/depth_net.h"

#include "core/config.h"
#include "models/geometry.h"

namespace hocc::baselines {

namespace nn = torch::nn;

namespace {

// mmdet BasicBlock with an identity shortcut: ReLU(BN(Conv3x3(ReLU(BN(Conv3x3 x)))) + x).
struct BasicBlockImpl : nn::Module {
  explicit BasicBlockImpl(int64_t c)
      : c1(register_module("c1", models::ConvBNAct(c, c, 3))),
        c2(register_module("c2", models::ConvBNAct(c, c, 3, 1, false))) {}
  torch::Tensor forward(const torch::Tensor& x) { return torch::relu(c2->forward(c1->forward(x)) + x); }
  models::ConvBNAct c1, c2;
};
TORCH_MODULE(BasicBlock);

}  // namespace

DepthNetConfig DepthNetConfig::from_config(const ConfigNode& node) {
  DepthNetConfig c;
  c.cm = models::get_choice(node, "type", "conv", {"conv", "cm"}) == "cm";
  if (c.cm) {
    c.mid_channels = models::get_int_in(node, "mid_channels", c.mid_channels, 1, 4096);
    c.blocks = models::get_int_in(node, "blocks", c.blocks, 0, 16);
    c.aspp = node.get<bool>("aspp", c.aspp);
    if (!c.aspp && node.has("aspp_mid_channels")) node.fail_key("aspp_mid_channels", "only with aspp: true");
    c.aspp_mid_channels = models::get_int_in(node, "aspp_mid_channels", c.mid_channels, 1, 4096);
  }
  node.finish();  // type: conv takes no other key
  return c;
}

torch::Tensor camera_vector(const models::FrameBatch& in, int64_t W_in, int64_t H_in) {
  const int64_t B = in.batch_size(), N = int64_t(in.cameras.size());
  const torch::Tensor T = in.T_ego_from_cam.to(torch::kDouble);
  TORCH_CHECK(T.dim() == 4 && T.size(0) == B && T.size(1) == N, "camera_vector: T_ego_from_cam must be [B, N, 4, 4]");
  std::vector<torch::Tensor> K_in, resize_inv;
  for (const CameraModel& c : in.cameras) {
    const torch::Tensor R = models::resize_aug(c, W_in, H_in);
    const torch::Tensor K =
        torch::tensor({c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0}, torch::kDouble).view({3, 3});
    const torch::Tensor Kr = R.matmul(K);
    K_in.push_back(torch::stack({Kr[0][0], Kr[1][1], Kr[0][2], Kr[1][2]}));
    resize_inv.push_back(torch::inverse(R));
  }
  const torch::Tensor intr = torch::stack(K_in).unsqueeze(0).expand({B, N, 4});
  const torch::Tensor eye = torch::eye(4, torch::kDouble);
  const torch::Tensor G = in.img_aug.defined() ? in.img_aug.to(torch::kDouble).matmul(torch::stack(resize_inv))
                                               : eye.slice(0, 0, 3).slice(1, 0, 3).expand({B, N, 3, 3});
  const torch::Tensor L = in.lidar_aug.defined() ? in.lidar_aug.to(torch::kDouble) : eye.expand({B, 4, 4});
  const torch::Tensor bda =
      torch::stack({L.select(1, 0).select(1, 0), L.select(1, 0).select(1, 1), L.select(1, 1).select(1, 0),
                    L.select(1, 1).select(1, 1), L.select(1, 2).select(1, 2)},
                   1);  // [B, 5]
  const torch::Tensor v =
      torch::cat({intr, G.slice(2, 0, 2).flatten(2), bda.unsqueeze(1).expand({B, N, 5}), T.slice(2, 0, 3).flatten(2)},
                 2);  // [B, N, 27]
  return v.reshape({B * N, kCameraVectorSize}).to(torch::kFloat);
}

CameraSEImpl::CameraSEImpl(int64_t c)
    : mlp_fc1(register_module("mlp_fc1", nn::Linear(kCameraVectorSize, c))),
      mlp_fc2(register_module("mlp_fc2", nn::Linear(c, c))),
      reduce(register_module("reduce", nn::Linear(c, c))),
      expand(register_module("expand", nn::Linear(c, c))) {}

torch::Tensor CameraSEImpl::gate(const torch::Tensor& m) {
  const torch::Tensor v = models::counted(mlp_fc2, torch::relu(models::counted(mlp_fc1, m)));
  return torch::sigmoid(models::counted(expand, torch::relu(models::counted(reduce, v))));
}

torch::Tensor CameraSEImpl::forward(const torch::Tensor& x, const torch::Tensor& m) {
  return x * gate(m).unsqueeze(2).unsqueeze(3);
}

AsppBranchImpl::AsppBranchImpl(int64_t in, int64_t out, int64_t k, int64_t dilation)
    : conv(register_module(
          "conv",
          nn::Conv2d(nn::Conv2dOptions(in, out, k).padding(dilation * (k / 2)).dilation(dilation).bias(false)))),
      bn(register_module("bn", nn::BatchNorm2d(out))) {}

torch::Tensor AsppBranchImpl::forward(const torch::Tensor& x) {
  return torch::relu(bn->forward(models::counted(conv, x)));
}

AsppImpl::AsppImpl(int64_t in, int64_t mid) {
  const int64_t dilations[4] = {1, 6, 12, 18};
  for (int i = 0; i < 4; ++i)
    branches.push_back(
        register_module("branch" + std::to_string(i), AsppBranch(in, mid, i == 0 ? 1 : 3, dilations[i])));
  branches.push_back(register_module("pool", AsppBranch(in, mid, 1, 1)));
  project = register_module("project", models::ConvBNAct(5 * mid, in, 1));
  dropout = register_module("dropout", nn::Dropout(0.5));
}

torch::Tensor AsppImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> ys;
  for (size_t i = 0; i < 4; ++i) ys.push_back(branches[i]->forward(x));
  // The pooled branch at 1 x 1, broadcast back (the reference's bilinear resize of a 1 x 1 map).
  ys.push_back(branches[4]->forward(x.mean({2, 3}, true)).expand_as(ys[0]));
  return dropout->forward(project->forward(torch::cat(ys, 1)));
}

CmDepthNetImpl::CmDepthNetImpl(int64_t in_channels, int64_t depth_bins, int64_t context_channels,
                               const DepthNetConfig& cfg) {
  const int64_t mid = cfg.mid_channels;
  reduce_conv = register_module("reduce_conv", models::ConvBNAct(in_channels, mid, 3));
  bn = register_module("bn", nn::BatchNorm1d(kCameraVectorSize));
  context_se = register_module("context_se", CameraSE(mid));
  context_conv = register_module("context_conv", nn::Conv2d(nn::Conv2dOptions(mid, context_channels, 1)));
  depth_se = register_module("depth_se", CameraSE(mid));
  depth_blocks = register_module("depth_blocks", nn::Sequential());
  for (int64_t b = 0; b < cfg.blocks; ++b) depth_blocks->push_back(BasicBlock(mid));
  if (cfg.aspp) aspp = register_module("aspp", Aspp(mid, cfg.aspp_mid_channels));
  depth_conv = register_module("depth_conv", nn::Conv2d(nn::Conv2dOptions(mid, depth_bins, 1)));
}

CmDepthNetImpl::Output CmDepthNetImpl::forward(const torch::Tensor& x_in, const torch::Tensor& cam) {
  TORCH_CHECK(cam.dim() == 2 && cam.size(0) == x_in.size(0) && cam.size(1) == kCameraVectorSize,
              "CmDepthNet: the camera vector must be [BN, 27] for ", x_in.size(0), " images");
  const torch::Tensor m = bn->forward(cam);
  const torch::Tensor x = reduce_conv->forward(x_in);
  Output out;
  out.context = models::counted(context_conv, context_se->forward(x, m));
  torch::Tensor d = depth_se->forward(x, m);
  if (!depth_blocks->is_empty()) d = depth_blocks->forward(d);
  if (aspp) d = aspp->forward(d);
  out.depth = torch::softmax(models::counted(depth_conv, d), 1);
  return out;
}

}  // namespace hocc::baselines
