// hocc simulate --config configs/data/<name>.yaml --out DIR: generates a simulated dataset
// (procedural scenes, the humanoid head rig's images and LiDAR, boxes, poses; data/sim/).
#include <cstdio>
#include <iostream>

#include "core/error.h"
#include "data/sim/simulator.h"
#include "eval/commands.h"

namespace hocc::cli {

void register_simulate(CLI::App& app, CommandContext& ctx) {
  auto* cmd =
      app.add_subcommand("simulate", "Generate a simulated dataset (scenes, walk, 6 cameras, LiDAR, boxes, poses)");
  auto config = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("--config", *config, "Data config (configs/data/*.yaml)")->required();
  cmd->add_option("--out", *out, "Output dataset folder (must not exist or be empty)")->required();
  cmd->callback([config, out, &ctx]() {
    const sim::DataConfig cfg = sim::DataConfig::load(*config);
    const sim::SimStats st = sim::simulate_dataset(cfg, *out);
    if (ctx.verbose)
      std::fprintf(stderr,
                   "simulate: %zu frames in %.1f s: scene %.1f s, camera rays %.1f s, shading %.1f s, lidar %.1f s, "
                   "dynamic %.1f s, encode+write %.1f s\n",
                   st.frames, st.total_s, st.scene_s, st.camera_cast_s, st.camera_shade_s,
                   st.lidar_cast_s + st.lidar_post_s, st.dynamic_s, st.encode_write_s);
    std::cout << *out << "\n";
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
