// Helpers of the tests that run the built `hocc` binary as a user would (tests/eval, tests/robustness),
// and their one-clip dataset (also the report's dataset page test).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "common/test_util.h"
#include "data/dataset.h"
#include "common/paths.h"

namespace hocc::test {

struct CliResult {
  int status;
  std::string output;  // stdout + stderr
};

/// Runs a shell command line, stdout and stderr captured together; status -1 when killed.
inline CliResult sh(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

/// A fresh (removed) folder under the temp dir, unique to this process.
inline std::filesystem::path cli_temp(const std::string& tag) { return temp_dir("cli_" + tag); }

/// A dataset of one clip "c0" (split val) of 2 frames, the humanoid rig at 1/16 scale, images of
/// one BGR colour, one LiDAR point per frame (two with `second_point`), no boxes and no labels.
inline std::filesystem::path tiny_cli_dataset(const std::filesystem::path& root, const std::string& name = "cli",
                                              const cv::Scalar& colour = {1, 2, 3}, bool second_point = false) {
  const std::filesystem::path cfg = std::filesystem::path(hocc::test::source_dir()) / "configs";
  Rig rig = Rig::load(cfg / "rig" / "humanoid_head.yaml");
  for (auto& c : rig.cameras) c.model = c.model.scaled(0.0625);
  DatasetMeta meta;
  meta.name = name;
  meta.clips = {"c0"};
  meta.splits = {{"val", {"c0"}}};
  DatasetWriter w(root, meta, cfg / "classes" / "home.yaml", GridSpec::humanoid(), rig);
  ClipInfo c;
  c.name = "c0";
  for (int f = 0; f < 2; ++f) {
    FrameInfo fi;
    fi.id = "00000" + std::to_string(f);
    fi.timestamp_s = 0.1 * f;
    c.frames.push_back(fi);
    for (const auto& cam : rig.cameras)
      w.write_image("c0", fi.id, cam.name, cv::Mat(cam.model.height, cam.model.width, CV_8UC3, colour));
    LidarSweep s;
    s.push_back({1, 0, -1.4f}, 0.3f, 2, -0.05f, 5, 0);
    if (second_point) s.push_back({2, 1, -1.0f}, 0.6f, 3, -0.02f, 9, 0);
    w.write_lidar("c0", fi.id, s);
    w.write_boxes("c0", fi.id, {});
  }
  w.write_clip(c);
  return root;
}

}  // namespace hocc::test
