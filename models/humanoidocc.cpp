#include "models/humanoidocc.h"

#include "core/config.h"
#include "core/error.h"
#include "models/point_label_loss.h"
#include "models/undistort.h"

namespace hocc::models {

HumanoidOccConfig HumanoidOccConfig::from_config(const ConfigNode& node, const ModelContext& ctx) {
  HumanoidOccConfig c;
  const std::string modality = get_choice(node, "modality", "both", {"both", "camera", "lidar"});
  c.use_camera = modality != "lidar";
  c.use_lidar = modality != "camera";
  c.projection = parse_projection_mode(
      get_choice(node, "projection", "distortion_aware", {"distortion_aware", "pinhole"}), node.where("projection"));
  c.undistorted_input = get_choice(node, "image_input", "raw", {"raw", "undistorted"}) == "undistorted";
  if (c.undistorted_input && c.projection != ProjectionMode::kPinhole)
    node.fail_key("image_input", "undistorted images are pinhole images: use projection: pinhole with them");
  c.past_frames = get_int_in(node, "past_frames", c.past_frames, 0, 3);
  read_image_size(node, &c.image_w, &c.image_h);
  c.output_stride = read_output_stride(node, ctx.grid, c.output_stride);
  c.bev_stride = read_bev_stride(node, ctx.grid, c.output_stride);
  const auto& d = ctx.grid.dims;
  if (node.has("image_backbone")) c.backbone = ResNetConfig::from_config(node.child("image_backbone"));
  else if (c.use_camera) node.fail_key("image_backbone", "required when the model uses cameras");
  if (node.has("fpn")) c.fpn = FPNConfig::from_config(node.child("fpn"));
  if (node.has("pillars")) {
    ConfigNode p = node.child("pillars");
    c.max_points = get_int_in(p, "max_points", c.max_points, 1, 1024);
    c.max_pillars = get_int_in(p, "max_pillars", c.max_pillars, 1, 10000000);
    p.finish();
  }
  c.pfn_channels = get_int_in(node, "pfn_channels", c.pfn_channels, 1, 4096);
  if (node.has("second")) c.second = SecondConfig::from_config(node.child("second"));
  c.query_channels = get_int_in(node, "query_channels", c.query_channels, 1, 4096);
  if (node.has("cross_attention")) c.attention = CrossAttnConfig::from_config(node.child("cross_attention"));
  if (c.attention.channels != c.query_channels)
    node.fail_key("cross_attention", "cross_attention.channels must equal query_channels");
  if (c.use_camera && c.attention.levels > c.fpn.num_outs)
    node.fail_key("cross_attention", "levels exceeds fpn.num_outs");
  c.fused_channels = get_int_in(node, "fused_channels", c.fused_channels, 1, 4096);
  if (node.has("bev_encoder")) c.bev = BevEncoderConfig::from_config(node.child("bev_encoder"));
  if (node.has("head")) c.head = OccHeadConfig::from_config(node.child("head"));
  const std::string skip = get_choice(node, "lidar_skip", "none", {"none", "occupancy", "occupancy_intensity"});
  c.lidar_skip_channels = skip == "none" ? 0 : skip == "occupancy" ? 1 : 2;
  if (c.lidar_skip_channels > 0 && !c.use_lidar)
    node.fail_key("lidar_skip", "needs the LiDAR (modality both or lidar)");
  c.image_semantic_aux = node.get<double>("image_semantic_aux", 0.0);
  c.lidar_semantic_aux = node.get<double>("lidar_semantic_aux", 0.0);
  if (c.image_semantic_aux < 0 || c.lidar_semantic_aux < 0)
    node.fail_key(c.image_semantic_aux < 0 ? "image_semantic_aux" : "lidar_semantic_aux", "must be >= 0");
  if (c.image_semantic_aux > 0 && !c.use_camera) node.fail_key("image_semantic_aux", "needs the cameras");
  if (c.lidar_semantic_aux > 0 && !c.use_lidar) node.fail_key("lidar_semantic_aux", "needs the LiDAR");
  c.aux_points = get_int_in(node, "aux_points", c.aux_points, 1, 1000000);
  // painting: a map turns it on; `false` keeps it off (an override of a config that has it).
  if (node.has("painting") && (node.child("painting").yaml().IsMap() || node.get<bool>("painting"))) {
    ConfigNode p = node.child("painting");
    if (!p.yaml().IsMap()) p.fail("expected a map {aux, local_channels, hidden} or false");
    if (!c.use_camera || !c.use_lidar) node.fail_key("painting", "needs the cameras and the LiDAR (modality both)");
    c.painting = true;
    c.paint.aux = p.get<double>("aux", c.paint.aux);
    if (c.paint.aux < 0) p.fail_key("aux", "must be >= 0");
    c.paint.local_channels = get_int_in(p, "local_channels", c.paint.local_channels, 1, 256);
    c.paint.hidden = get_int_in(p, "hidden", c.paint.hidden, 1, 4096);
    p.finish();
  }
  c.head.z_bins = d.z() / c.output_stride;
  c.head.upsample = c.bev_stride / c.output_stride;
  c.head.extra_channels = c.lidar_skip_channels;
  int64_t total = 1;
  for (auto st : c.second.strides) total *= st;
  if ((d.x() / c.bev_stride) % total || (d.y() / c.bev_stride) % total)
    node.fail_key("second", "the BEV size (grid / bev_stride) must be divisible by the product of second.strides (" +
                                std::to_string(total) + ")");
  return c;
}

HumanoidOccImpl::HumanoidOccImpl(const HumanoidOccConfig& cfg, const ModelContext& ctx)
    : cfg_(cfg), ctx_(ctx), history_(cfg.past_frames, BevGrid{}) {
  const GridSpec& g = ctx.grid;
  const int64_t s = cfg.bev_stride;
  bev_ = BevGrid{g.min_m.x(), g.min_m.y(), g.voxel_m * double(s), g.dims.x() / s, g.dims.y() / s};
  history_ = HistoryQueue(cfg.past_frames, bev_);
  pillar_grid_ = PillarGrid{g.min_m.x(), g.min_m.y(), g.min_m.z(), g.max_m.x(),    g.max_m.y(),    g.max_m.z(),
                            bev_.cell_m, bev_.nx,     bev_.ny,     cfg.max_points, cfg.max_pillars};
  const int64_t Cq = cfg.query_channels;
  if (cfg.use_camera) {
    backbone_ = register_module("image_backbone", ResNet(cfg.backbone));
    std::vector<int64_t> chans;
    for (auto st : cfg.backbone.out_stages) chans.push_back(cfg.backbone.stage_channels(st));
    fpn_ = register_module("image_neck", FPN(chans, cfg.fpn));
    blocks_.insert(blocks_.end(), {"image_backbone", "image_neck"});
  }
  if (cfg.use_lidar) {
    pfn_ = register_module("pillar_net", PillarFeatureNet(cfg.pfn_channels));
    second_ = register_module("lidar_backbone", Second(cfg.pfn_channels, cfg.second));
    lidar_proj_ = register_module("lidar_proj", ConvBNAct(second_->out_channels(), Cq, 1));
    blocks_.insert(blocks_.end(), {"pillar_net", "lidar_backbone", "lidar_proj"});
  }
  if (cfg.use_camera) {
    pos_ = register_module("bev_position", BevPosition(Cq, bev_.nx, bev_.ny));
    if (!cfg.use_lidar) query_embed_ = register_parameter("query_embed", torch::zeros({1, Cq, 1, 1}));
    attention_ = register_module("cross_attention", SpatialCrossAttention(cfg.attention, cfg.fpn.out_channels));
    anchors_ = register_buffer("anchors", attention_->anchors(bev_));
    blocks_.insert(blocks_.end(), {"bev_position", "cross_attention"});
  }
  const int64_t fuse_in = (cfg.use_lidar ? Cq : 0) + (cfg.use_camera ? Cq : 0);
  fuse_ = register_module("fusion", ConvBNAct(fuse_in, cfg.fused_channels, 1));
  bev_encoder_ = register_module("bev_encoder", BevEncoder(cfg.fused_channels * (1 + cfg.past_frames), cfg.bev));
  head_ = register_module("head", ChannelToHeightHead(cfg.bev.out_channels, ctx.num_classes, cfg.head));
  blocks_.insert(blocks_.end(), {"fusion", "bev_encoder", "head"});
  // Training-only classifiers (no work at inference: 0 GFLOPs in model_info, their parameters counted).
  if (cfg.image_semantic_aux > 0) {
    image_aux_ = register_module("image_aux", torch::nn::Linear(cfg.fpn.out_channels, ctx.num_classes));
    blocks_.push_back("image_aux");
  }
  if (cfg.lidar_semantic_aux > 0) {
    lidar_aux_ = register_module("lidar_aux", torch::nn::Linear(Cq, ctx.num_classes));
    blocks_.push_back("lidar_aux");
  }
  if (cfg.painting) {
    painter_ = register_module("painter", PointPainter(cfg.fpn.out_channels, ctx.num_classes, cfg.paint));
    blocks_.push_back("painter");
  }
}

GridSpec HumanoidOccImpl::output_grid() const {
  const GridSpec& g = ctx_.grid;
  return GridSpec::from_range(g.min_m, g.max_m, g.voxel_m * double(cfg_.output_stride), "humanoidocc output grid");
}

std::pair<int64_t, int64_t> HumanoidOccImpl::image_size() const {
  return cfg_.use_camera ? std::pair<int64_t, int64_t>{cfg_.image_w, cfg_.image_h} : std::pair<int64_t, int64_t>{0, 0};
}

ModelOutput HumanoidOccImpl::forward(const FrameBatch& in) {
  const int64_t B = in.batch_size();
  // The auxiliary losses need the training loader's point labels.
  const bool aux = is_training() && int64_t(in.point_labels.size()) == B;
  torch::Tensor aux_loss;
  auto add_aux = [&](const torch::Tensor& l) { aux_loss = aux_loss.defined() ? aux_loss + l : l; };
  torch::Tensor q_lidar;
  if (cfg_.use_lidar) {
    TORCH_CHECK(int64_t(in.points.size()) == B, "HumanoidOcc: one point tensor per sample is needed");
    torch::Tensor canvas;
    {
      MacScope sc("pillar_net");
      Pillars p = voxelize(in.points, pillar_grid_);
      torch::Tensor f = pfn_->forward(decorate(p, pillar_grid_));
      canvas = scatter_pillars(f, p.coords, B, bev_.nx, bev_.ny);
    }
    MacScope sc("lidar_backbone");
    torch::Tensor y = second_->forward(canvas);
    MacScope sc2("lidar_proj");
    q_lidar = lidar_proj_->forward(y);
    if (aux && lidar_aux_)
      add_aux(cfg_.lidar_semantic_aux * bev_point_label_loss(q_lidar, lidar_aux_, in.points, in.point_labels, bev_,
                                                             cfg_.aux_points, ctx_.free_id, ctx_.ignore_id));
  }
  torch::Tensor cam_bev;
  std::vector<torch::Tensor> feats;
  std::vector<CameraModel> cams;
  if (cfg_.use_camera) {
    TORCH_CHECK(in.images.defined() && in.images.dim() == 5, "HumanoidOcc: images must be [B, N, 3, H, W]");
    const int64_t N = in.images.size(1);
    TORCH_CHECK(int64_t(in.cameras.size()) == N, "HumanoidOcc: ", in.cameras.size(), " camera models for ", N,
                " images");
    TORCH_CHECK(in.images.size(3) == cfg_.image_h && in.images.size(4) == cfg_.image_w, "HumanoidOcc: images must be ",
                cfg_.image_w, "x", cfg_.image_h, " (W x H)");
    {
      MacScope sc("image_backbone");
      feats = backbone_->forward(in.images.flatten(0, 1));
    }
    {
      MacScope sc("image_neck");
      feats = fpn_->forward(feats);
    }
    MacScope sc("cross_attention");
    // Reference points in the (augmented) ego frame, mapped back to the true ego frame (InverseAug).
    torch::Tensor ref = unaugment_points(anchors_.unsqueeze(0).expand({B, anchors_.size(0), 3}), in.lidar_aug);
    cams = in.cameras;
    if (cfg_.undistorted_input)
      for (auto& c : cams) c = undistorted_camera(c);
    if (aux && image_aux_)
      add_aux(cfg_.image_semantic_aux * image_point_label_loss(feats[0], image_aux_, in.points, in.point_labels,
                                                               in.lidar_aug, cams, in.T_ego_from_cam, in.img_aug,
                                                               cfg_.image_w, cfg_.image_h, cfg_.projection,
                                                               cfg_.aux_points, ctx_.free_id, ctx_.ignore_id));
    CameraProjection proj =
        project_to_cameras(ref, cams, in.T_ego_from_cam, in.img_aug, cfg_.image_w, cfg_.image_h, cfg_.projection);
    torch::Tensor query = (cfg_.use_lidar ? q_lidar : query_embed_.expand({B, -1, bev_.nx, bev_.ny})) + pos_->forward();
    cam_bev = attention_->forward(query, feats, proj, N);
  }
  torch::Tensor fused;
  {
    MacScope sc("fusion");
    std::vector<torch::Tensor> parts;
    if (q_lidar.defined()) parts.push_back(q_lidar);
    if (cam_bev.defined()) parts.push_back(cam_bev);
    fused = fuse_->forward(torch::cat(parts, 1));
  }
  torch::Tensor seq = history_.fuse(fused, in.pose_or_identity(), in.sequence_start);
  torch::Tensor bev;
  {
    MacScope sc("bev_encoder");
    bev = bev_encoder_->forward(seq);
  }
  MacScope sc("head");
  torch::Tensor skip = cfg_.lidar_skip_channels > 0
                           ? lidar_occupancy(in.points, output_grid(), cfg_.lidar_skip_channels == 2)
                           : torch::Tensor();
  torch::Tensor logits = head_->forward(bev, skip);
  if (painter_) {
    MacScope sc3("painter");
    const GridSpec og = output_grid();
    std::vector<SweepVoxels> vox;
    for (int64_t b = 0; b < B; ++b)
      vox.push_back(sweep_voxels(in.points[size_t(b)], aux ? in.point_labels[size_t(b)] : torch::Tensor(), og,
                                 ctx_.num_classes, ctx_.free_id, ctx_.ignore_id));
    const std::vector<torch::Tensor> scores =
        painter_->forward(in.images.flatten(0, 1), feats[0], vox, in.lidar_aug, cams, in.T_ego_from_cam, in.img_aug,
                          cfg_.image_w, cfg_.image_h, cfg_.projection);
    logits = add_voxel_scores(logits, vox, scores);
    if (aux && cfg_.paint.aux > 0) add_aux(cfg_.paint.aux * voxel_score_loss(vox, scores));
  }
  return ModelOutput{logits, aux_loss};
}

std::string HumanoidOccImpl::modality() const {
  return cfg_.use_camera && cfg_.use_lidar ? "camera+lidar" : cfg_.use_camera ? "camera" : "lidar";
}

void register_humanoidocc() {
  register_model({"humanoidocc", "HumanoidOcc", "camera+lidar",
                  [](const ConfigNode& cfg, const ModelContext& ctx) -> std::shared_ptr<OccupancyModel> {
                    return std::make_shared<HumanoidOccImpl>(HumanoidOccConfig::from_config(cfg, ctx), ctx);
                  }});
}

}  // namespace hocc::models
