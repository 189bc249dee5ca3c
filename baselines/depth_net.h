// The camera-aware depth net of BEVDepth / FB-OCC (CM_DepthNet, fbbev/modules/depth_net.py;
// models.md 3.1), selectable in the LSS camera branch (baselines/lss.h) with
//   depth_net: {type: cm, mid_channels: 512, aspp: true, aspp_mid_channels: 512, blocks: 3}
// (`type: conv`, the default, is LSS's plain 1x1 depth / context conv).
//
//   x = ReLU(BN(Conv3x3(C_in -> mid)))                              reduce_conv
//   m = BN1d(camera_vector)                                          bn (27 features)
//   context = Conv1x1(mid -> C)(SE(x, MLP(m)))                      context_se, context_conv
//   depth   = softmax_D(Conv1x1(mid -> D)(ASPP(blocks x BasicBlock(SE'(x, MLP'(m))))))
//             depth_se, depth_blocks, aspp, depth_conv
// MLP = Linear(27 -> mid) -> ReLU -> Linear(mid -> mid); SE(x, v) = x * sigmoid(W2 ReLU(W1 v + b1) + b2)
// (the reference's 1x1 convs on a 1x1 map, as Linear layers). ASPP: 1x1 and 3x3 dilated 6, 12, 18
// Conv-BN-ReLU branches plus a global-average-pool 1x1 Conv-BN-ReLU branch (broadcast back), all
// C_in = mid -> aspp_mid, concatenated, Conv1x1(5 aspp_mid -> mid)-BN-ReLU, Dropout(0.5). BasicBlock is
// mmdet's (two Conv3x3-BN, identity shortcut, ReLU). No DCN (FB-OCC's use_dcn = False).
//
// Differences from the reference: reduce_conv has no bias (a bias before BN has no effect and no
// gradient; 512 parameters fewer at mid 512); the weights keep libtorch's default initialisation.
// In training the two BatchNorms that see one value per image (BN1d of the camera vector, the ASPP
// pool branch) need B x N >= 2 images, as in the reference.
#pragma once

#include "models/model.h"

namespace hocc::baselines {

/// `depth_net` of the LSS camera config. Keys: type (conv | cm); with cm: mid_channels (512),
/// blocks (3, 0..16), aspp (true), aspp_mid_channels (mid_channels; only with aspp).
struct DepthNetConfig {
  bool cm = false;  ///< false: the plain 1x1 conv to D + C (after the optional depth_encoder)
  int64_t mid_channels = 512;
  int64_t blocks = 3;
  bool aspp = true;
  int64_t aspp_mid_channels = 512;
  static DepthNetConfig from_config(const ConfigNode& node);
};

inline constexpr int64_t kCameraVectorSize = 27;

/// BEVDepth's camera vector per image, [B N, 27] float (image order b-major, as the images):
///   0..3   fx, fy, cx, cy: the pinhole part of the camera model in pixels of the network input
///          image under the plain resize (resize_aug K; the distortion is not in the vector)
///   4..9   G00, G01, G02, G10, G11, G12 of the image augmentation beyond the resize,
///          G = img_aug resize_aug^-1 (input pixels of the plain resize -> augmented input pixels;
///          pixels): the reference's post_rot / post_tran with the resize moved into K, so that
///          G K is the reference's post_rot K. Identity (1 0 0 0 1 0) when img_aug is undefined,
///          which is what hocc's loaders give (they apply no image augmentation).
///   10..14 L00, L01, L10, L11, L22 of the BEV augmentation lidar_aug (augmented <- true ego;
///          the reference's bda); identity when undefined (no BEV augmentation in hocc's loaders).
///   15..26 T_ego_from_cam[:3, :4] row-major: rotation camera (OpenCV optical) -> ego and the
///          camera centre in the ego frame, metres (the reference's sensor2ego).
torch::Tensor camera_vector(const models::FrameBatch& in, int64_t W_in, int64_t H_in);

/// The camera-aware squeeze-excitation of one branch: x * sigmoid(expand(ReLU(reduce(MLP(m))))).
struct CameraSEImpl : torch::nn::Module {
  explicit CameraSEImpl(int64_t channels);
  /// x [BN, channels, h, w], m [BN, 27] (normalised camera vector) -> [BN, channels, h, w].
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& m);
  /// The gate sigmoid(...) [BN, channels].
  torch::Tensor gate(const torch::Tensor& m);
  torch::nn::Linear mlp_fc1{nullptr}, mlp_fc2{nullptr}, reduce{nullptr}, expand{nullptr};
};
TORCH_MODULE(CameraSE);

/// Conv (k x k, dilation d, padding d k / 2, no bias) + BN + ReLU: one ASPP branch.
struct AsppBranchImpl : torch::nn::Module {
  AsppBranchImpl(int64_t in, int64_t out, int64_t k, int64_t dilation);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
};
TORCH_MODULE(AsppBranch);

/// ASPP (DeepLab v3 as in BEVDepth): [BN, in, h, w] -> [BN, in, h, w], the spatial size kept.
struct AsppImpl : torch::nn::Module {
  AsppImpl(int64_t in, int64_t mid);
  torch::Tensor forward(const torch::Tensor& x);
  std::vector<AsppBranch> branches;  ///< 1x1, then 3x3 at dilations 6, 12, 18, then the pooled 1x1
  models::ConvBNAct project{nullptr};
  torch::nn::Dropout dropout{nullptr};
};
TORCH_MODULE(Aspp);

struct CmDepthNetImpl : torch::nn::Module {
  CmDepthNetImpl(int64_t in_channels, int64_t depth_bins, int64_t context_channels, const DepthNetConfig& cfg);
  struct Output {
    torch::Tensor depth;    ///< [BN, D, h, w] softmax over the bins
    torch::Tensor context;  ///< [BN, C, h, w]
  };
  /// x [BN, in_channels, h, w] image features, cam [BN, 27] camera_vector().
  Output forward(const torch::Tensor& x, const torch::Tensor& cam);
  models::ConvBNAct reduce_conv{nullptr};
  torch::nn::BatchNorm1d bn{nullptr};
  CameraSE context_se{nullptr}, depth_se{nullptr};
  torch::nn::Conv2d context_conv{nullptr}, depth_conv{nullptr};
  torch::nn::Sequential depth_blocks{nullptr};
  Aspp aspp{nullptr};  ///< null with aspp: false
};
TORCH_MODULE(CmDepthNet);

}  // namespace hocc::baselines
