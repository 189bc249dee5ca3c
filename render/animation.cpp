#include "render/animation.h"

#include <webp/encode.h>
#include <webp/mux.h>

#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace hocc::render {

std::string encode_animated_webp(const std::vector<cv::Mat>& frames, const AnimationOptions& opt) {
  if (frames.empty()) throw InputError("animation: no frames");
  const int w = frames[0].cols, h = frames[0].rows;
  for (size_t n = 0; n < frames.size(); ++n)
    if (frames[n].cols != w || frames[n].rows != h || frames[n].type() != CV_8UC3)
      throw InputError("animation: frame " + std::to_string(n) + " is not a " + std::to_string(w) + "x" +
                       std::to_string(h) + " BGR image");
  WebPAnimEncoderOptions eo;
  if (!WebPAnimEncoderOptionsInit(&eo)) throw std::runtime_error("animation: libwebp version mismatch");
  eo.anim_params.loop_count = opt.loop_count;
  eo.allow_mixed = 0;
  std::unique_ptr<WebPAnimEncoder, void (*)(WebPAnimEncoder*)> enc(WebPAnimEncoderNew(w, h, &eo),
                                                                   WebPAnimEncoderDelete);
  if (!enc) throw std::runtime_error("animation: WebPAnimEncoderNew failed");
  WebPConfig cfg;
  if (!WebPConfigInit(&cfg)) throw std::runtime_error("animation: WebPConfigInit failed");
  cfg.lossless = opt.lossless ? 1 : 0;
  cfg.quality = opt.quality;
  cfg.method = 4;
  cfg.thread_level = 0;  // deterministic output
  int ts = 0;
  for (const cv::Mat& f : frames) {
    cv::Mat rgb;
    cv::cvtColor(f, rgb, cv::COLOR_BGR2RGB);
    WebPPicture pic;
    if (!WebPPictureInit(&pic)) throw std::runtime_error("animation: WebPPictureInit failed");
    pic.width = w;
    pic.height = h;
    pic.use_argb = 1;
    if (!WebPPictureImportRGB(&pic, rgb.data, int(rgb.step))) {
      WebPPictureFree(&pic);
      throw std::runtime_error("animation: out of memory importing a frame");
    }
    const int ok = WebPAnimEncoderAdd(enc.get(), &pic, ts, &cfg);
    WebPPictureFree(&pic);
    if (!ok) throw std::runtime_error(std::string("animation: ") + WebPAnimEncoderGetError(enc.get()));
    ts += opt.frame_ms;
  }
  WebPAnimEncoderAdd(enc.get(), nullptr, ts, nullptr);
  WebPData data;
  WebPDataInit(&data);
  if (!WebPAnimEncoderAssemble(enc.get(), &data))
    throw std::runtime_error(std::string("animation: ") + WebPAnimEncoderGetError(enc.get()));
  std::string out(reinterpret_cast<const char*>(data.bytes), data.size);
  WebPDataClear(&data);
  return out;
}

void write_animated_webp(const std::filesystem::path& path, const std::vector<cv::Mat>& frames,
                         const AnimationOptions& options) {
  write_file_atomically(path, encode_animated_webp(frames, options));
}

std::vector<cv::Mat> turntable_frames(Renderer& renderer, const GridSpec& grid, const std::vector<uint8_t>& labels,
                                      const VoxelPalette& palette, const RenderOptions& options, int num_frames,
                                      double elevation_deg) {
  if (num_frames < 1) throw InputError("turntable: need at least one frame");
  std::vector<cv::Mat> out;
  for (int n = 0; n < num_frames; ++n)
    out.push_back(render_grid(renderer, grid, labels, palette,
                              ViewCamera::orbit(grid, 360.0 * n / num_frames, elevation_deg), options));
  return out;
}

}  // namespace hocc::render
