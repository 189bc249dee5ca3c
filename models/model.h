// The occupancy-model interface that HumanoidOcc and the baselines implement, the registry that
// turns a YAML config into a model, and helpers the training / inference runners share.
//
// Config (configs/models/*.yaml):
//   model: humanoidocc     # a registered model
//   seed: 0                # seeds the weight initialisation
//   network: {...}         # read by the model; unknown keys are errors
//   loss: {...}            # LossConfig (models/losses.h), read by the training runner
//   train: {...}           # the training runner's section
// Example: configs/models/humanoidocc_small.yaml.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/grid.h"
#include "core/transform.h"
#include "models/common.h"

namespace hocc::models {

/// One batch of B synchronised frames (one per sample; consecutive calls are consecutive frames
/// of each sample's sequence when temporal fusion is on).
struct FrameBatch {
  /// [B, N, 3, H, W] float, RGB normalised with ImageNet mean / std (image_to_tensor), at the
  /// model's input size; for image_input: undistorted, already remapped (ImageUndistorter).
  /// May be undefined for modality lidar.
  torch::Tensor images;
  /// B tensors [P_b, 4] float: x, y, z (metres, this frame's ego frame, after LiDAR augmentation
  /// when lidar_aug is set) and intensity (0..1). May be empty for modality camera.
  std::vector<torch::Tensor> points;
  /// B tensors [P_b] uint8: each point's annotated class id (255 = unlabelled), aligned with
  /// `points`; filled by the training loader only (auxiliary point-label losses), else empty.
  std::vector<torch::Tensor> point_labels;
  /// [B, X', Y', Z'] int64: the occupancy loss's target on output_grid() (class ids; ignore_id where
  /// the label mask hides a voxel), filled by the trainer only (depth targets from the ground
  /// truth, baselines/lss.h), else undefined.
  torch::Tensor labels;
  /// The N cameras' intrinsics at their full resolution (the rig's; the same for every sample).
  std::vector<CameraModel> cameras;
  /// [B, N, 4, 4] float64: camera (OpenCV optical frame) -> ego of this frame, including the
  /// frame's head tilt (T_ego_from_rig * T_rig_from_cam).
  torch::Tensor T_ego_from_cam;
  /// [B, N, 3, 3] float64 full-resolution pixels -> input pixels (resize / crop / flip), or
  /// undefined for the plain resize (resize_aug).
  torch::Tensor img_aug;
  /// [B, 4, 4] float64 augmented ego <- true ego (BEV / LiDAR augmentation), or undefined. The
  /// labels must be augmented the same way; reference points are mapped back (InverseAug).
  torch::Tensor lidar_aug;
  /// [B, 4, 4] float64 odometry pose T_world_from_ego (temporal fusion).
  torch::Tensor T_world_from_ego;
  /// [B] bool: the sample starts a new sequence (its history is dropped), or undefined.
  torch::Tensor sequence_start;
  int64_t batch_size() const;
  /// T_world_from_ego, or identity poses [B, 4, 4] when the batch has none (no temporal motion).
  torch::Tensor pose_or_identity() const;
};

struct ModelOutput {
  /// [B, K, X', Y', Z'] float class logits on output_grid (x-major like the dataset grid:
  /// logits[b, :, i, j, k] is voxel (i, j, k)). X' = X / stride etc.
  torch::Tensor logits;
  /// Scalar, already weighted auxiliary training loss (e.g. HumanoidOcc's image_semantic_aux),
  /// added to the occupancy loss by the trainer; undefined when the model has none.
  torch::Tensor aux_loss;
};

/// What a model needs to know about the dataset it runs on.
struct ModelContext {
  GridSpec grid;            ///< the dataset's occupancy grid
  int64_t num_classes = 0;  ///< label ids 0..K-1 (ClassSet::num_ids)
  int64_t free_id = 0;      ///< the empty class
  int64_t ignore_id = 255;
};

struct BlockInfo {
  std::string name;
  int64_t params = 0;
  double gflops = 0;  ///< forward, per batch (2 x MACs of Conv / Linear layers)
};

class OccupancyModel : public torch::nn::Module {
 public:
  virtual ModelOutput forward(const FrameBatch& batch) = 0;
  /// Drops the temporal history of every sample.
  virtual void reset_history() {}
  /// Temporal fusion on / off (off: past frames are replaced by the current one).
  virtual void set_history_enabled(bool) {}
  /// Grid of the logits: the dataset grid coarsened by output_stride() on every axis.
  virtual GridSpec output_grid() const = 0;
  virtual int64_t output_stride() const = 0;
  /// Network input image size (W, H); (0, 0) when the model takes no images.
  /// True when the model expects images remapped to pinhole cameras (image_input: undistorted):
  /// the runners then apply models::ImageUndistorter to every raw image before the resize.
  virtual bool undistorted_input() const { return false; }
  virtual std::pair<int64_t, int64_t> image_size() const = 0;
  /// Top-level blocks in forward order (names of registered child modules).
  virtual std::vector<std::string> blocks() const = 0;
  virtual std::string name() const = 0;
  /// The sensors this instance uses: "camera", "lidar", "camera+lidar" or "none".
  virtual std::string modality() const = 0;
  /// False for the non-learned reference predictors (baselines/references.h): the training
  /// runner then calls observe() once per frame of the split and finish_fit() at the end, and
  /// takes no gradient step.
  virtual bool learned() const { return true; }
  /// One batch of the split and its targets [B, X', Y', Z'] int64 on output_grid() (ignore where
  /// unscored), for a non-learned model to count.
  virtual void observe(const FrameBatch& /*batch*/, const torch::Tensor& /*target*/) {}
  virtual void finish_fit() {}
};

using ModelFactory = std::function<std::shared_ptr<OccupancyModel>(const ConfigNode& cfg, const ModelContext& ctx)>;

/// Reads `image_size: [W, H]` (pixels, each >= 32) into *w, *h when the key is present.
void read_image_size(const ConfigNode& node, int64_t* w, int64_t* h);
/// Reads `output_stride` (1, 2 or 4; `fallback` when absent) and checks that it divides the grid
/// on every axis; errors name the key.
int64_t read_output_stride(const ConfigNode& node, const GridSpec& grid, int64_t fallback);
/// Reads `bev_stride` (BEV cell = bev_stride x dataset voxel; default `output_stride`): a multiple
/// of output_stride by 1, 2 or 4 that divides the grid's x and y. The head upsamples the BEV
/// features by bev_stride / output_stride, so a coarse BEV can predict the full-resolution grid.
int64_t read_bev_stride(const ConfigNode& node, const GridSpec& grid, int64_t output_stride);

/// A registered model: its config name (`model:`), the name tables and the report show, the
/// sensors it uses unless its config says otherwise ("camera", "lidar", "camera+lidar", or "none"
/// for the input-free prior), and its factory.
struct ModelEntry {
  std::string name;
  std::string display_name;
  std::string modality;
  ModelFactory factory;
};
/// Adds (or replaces) a model in the registry. Each model's own file calls it from its library's
/// registration function (models: built in; baselines::register_baselines()).
void register_model(ModelEntry entry);
std::vector<std::string> registered_models();
/// The entry of a registered model; InputError naming the known models when there is none.
ModelEntry model_entry(const std::string& name);
/// Builds the model the config names (`model: <name>`) from its `network` section, seeded with
/// `seed` (default 0) so construction is deterministic; unknown keys of `network` are errors (the
/// caller finishes the root after reading its own sections). Bad config -> InputError naming the key.
std::shared_ptr<OccupancyModel> create_model(const ConfigNode& cfg, const ModelContext& ctx);
/// Loads a config file and builds its model; also validates `loss` and accepts `train` (not
/// checked here), any other root key is an error.
std::shared_ptr<OccupancyModel> load_model(const std::string& yaml_path, const ModelContext& ctx);

/// Parameters and forward GFLOPs per block of one forward pass of `batch` (no grad, eval mode;
/// the mode is restored). The history is reset before and after.
std::vector<BlockInfo> model_info(OccupancyModel& model, const FrameBatch& batch);
/// A plain-text table of model_info (for `hocc model-info`).
std::string format_model_info(const std::vector<BlockInfo>& info);

/// A random but well-formed batch for the model: images N(0, 1), `num_points` LiDAR points
/// uniform in the grid, the given cameras and extrinsics, identity poses.
FrameBatch synthetic_batch(const OccupancyModel& model, const ModelContext& ctx, const std::vector<CameraModel>& cams,
                           const std::vector<Transform>& T_ego_from_cam, int64_t batch, int64_t num_points,
                           uint64_t seed);

/// BGR 8-bit image -> [3, H, W] float RGB, resized (INTER_AREA) to W x H and normalised with the
/// ImageNet mean / std.
torch::Tensor image_to_tensor(const cv::Mat& bgr, int64_t W, int64_t H);

/// Labels [B, X, Y, Z] (uint8 / int64) -> [B, X/s, Y/s, Z/s] int64 targets for a model with
/// output stride s: per coarse voxel, ignore if all children are ignore, else the most frequent
/// non-free class among the valid children (ties -> lower id) if any, else free.
torch::Tensor downsample_labels(const torch::Tensor& labels, int64_t s, int64_t free_id, int64_t ignore_id);
/// Logits [B, K, X', Y', Z'] -> [B, K, X' s, Y' s, Z' s] by nearest repetition (argmax-exact).
torch::Tensor upsample_logits(const torch::Tensor& logits, int64_t s);

}  // namespace hocc::models
