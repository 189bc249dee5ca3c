// Animated WebP from a sequence of images (frame sequences of a clip, turntables of one grid).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/grid.h"
#include "render/voxel_renderer.h"

namespace hocc::render {

struct AnimationOptions {
  int frame_ms = 100;    ///< display time of each frame, milliseconds
  float quality = 80.f;  ///< lossy quality 0..100 (ignored when lossless)
  bool lossless = false;
  int loop_count = 0;  ///< 0 = loop forever
};

/// Encodes BGR 8-bit frames of equal size as an animated WebP (libwebp's WebPAnimEncoder) and
/// returns the file's bytes. Deterministic for the same frames and options. Throws InputError when
/// there are no frames or their sizes differ.
std::string encode_animated_webp(const std::vector<cv::Mat>& frames, const AnimationOptions& options);
/// Same, written atomically to `path`.
void write_animated_webp(const std::filesystem::path& path, const std::vector<cv::Mat>& frames,
                         const AnimationOptions& options);

/// A turntable: `num_frames` orbit views of one grid at azimuths 0, 360/n, ... degrees (elevation
/// `elevation_deg`), rendered with `options`.
std::vector<cv::Mat> turntable_frames(Renderer& renderer, const GridSpec& grid, const std::vector<uint8_t>& labels,
                                      const VoxelPalette& palette, const RenderOptions& options, int num_frames = 24,
                                      double elevation_deg = 35);

}  // namespace hocc::render
