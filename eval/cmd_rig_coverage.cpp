// hocc rig-coverage: what a rig on the humanoid's body can see (data/rig/coverage.h, docs/RIG.md).
//
//   hocc rig-coverage --rig RIG.yaml [--rig RIG2.yaml ...] [--body BODY.yaml] [--scene DATA.yaml
//                     [--clip N] [--frame F]] [--poses none,walk,carry,reach] [--radii 0.5,1,2] --out DIR
//
// DIR gets coverage.json (every figure of every rig and pose), tables/rig_coverage.md / .csv (the
// figures side by side, a row per rig and pose), tables/rig_overlaps.md / .csv, one folder of images per rig and
// index.html showing them. Filled under a temporary name and renamed into place when complete.
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/names.h"
#include "core/progress.h"
#include "core/rig.h"
#include "data/rig/coverage.h"
#include "data/rig/coverage_output.h"
#include "data/sim/simulator.h"
#include "eval/commands.h"
#include "render/report.h"
#include "render/rig_tables.h"

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {

struct CoverageArgs {
  std::vector<std::string> rigs;
  std::string body, scene, out, poses = "none,walk,carry,reach", radii = "0.5,1,2";
  int clip = 0, frame = 0, threads = 0;
  bool force = false;
};

std::vector<double> parse_radii(const std::string& s) {
  std::vector<double> out;
  for (const std::string& item : split_comma_list(s)) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(v > 0 && v <= 10))
      throw InputError("--radii: '" + item + "' is not a radius in (0, 10] m");
    out.push_back(v);
  }
  if (out.empty()) throw InputError("--radii: no radius given");
  return out;
}

std::string html_page(const std::vector<rig::RigCoverage>& all, const std::vector<std::vector<std::string>>& images,
                      const render::Table& figures, const render::Table& overlaps, const std::string& world) {
  std::string h =
      "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>hocc rig coverage</title><style>"
      "body{font-family:system-ui,sans-serif;margin:2em;max-width:1400px;color:#222}"
      "table{border-collapse:collapse;font-size:13px;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 6px;"
      "text-align:right}th{background:#f3f3f3}td:first-child,td:nth-child(2){text-align:left}.best{font-weight:bold}"
      "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}figcaption{font-size:13px;color:#555}"
      "</style></head><body><h1>Rig coverage</h1><p>World: " +
      world + ". Definitions: docs/RIG.md. Figures as JSON: <a href=\"coverage.json\">coverage.json</a>.</p>" +
      figures.html() + overlaps.html();
  for (size_t r = 0; r < all.size(); ++r) {
    h += "<h2>" + all[r].rig + "</h2>";
    for (const std::string& img : images[r])
      h += "<figure><a href=\"" + all[r].rig + "/" + img + "\"><img src=\"" + all[r].rig + "/" + img +
           "\" width=\"480\" alt=\"" + img + "\"></a><figcaption>" + img + "</figcaption></figure>";
  }
  return h + "</body></html>\n";
}

}  // namespace

void register_rig_coverage(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("rig-coverage",
                                 "What a rig on the humanoid's body sees: grid and floor coverage, blind spots, "
                                 "self-occlusion, camera overlaps");
  auto a = std::make_shared<CoverageArgs>();
  cmd->add_option("--rig", a->rigs, "Rig config (configs/rig/*.yaml); repeat to compare rigs side by side")->required();
  cmd->add_option("--body", a->body, "Body config (configs/body/*.yaml; default: configs/body/humanoid.yaml's values)");
  cmd->add_option("--scene", a->scene, "Data config whose simulated scene surrounds the robot (default: a flat floor)");
  cmd->add_option("--clip", a->clip, "With --scene: the clip index")->check(CLI::NonNegativeNumber);
  cmd->add_option("--frame", a->frame, "With --scene: the frame in the clip")->check(CLI::NonNegativeNumber);
  cmd->add_option("--poses", a->poses, "Body poses, comma-separated: none, walk, carry, reach")->capture_default_str();
  cmd->add_option("--radii", a->radii, "Floor discs around the feet, metres, comma-separated")->capture_default_str();
  add_threads_option(cmd, a->threads, "Worker threads");
  cmd->add_option("--out", a->out, "Output folder (must not exist unless --force)")->required();
  cmd->add_flag("--force", a->force, "Replace an existing output folder");
  cmd->callback([a, &ctx]() {
    rig::CoverageOptions opt;
    opt.threads = a->threads;
    opt.floor_radii_m = parse_radii(a->radii);
    opt.map_half_m = std::max(opt.map_half_m, *std::max_element(opt.floor_radii_m.begin(), opt.floor_radii_m.end()));
    const rig::BodySpec body = a->body.empty() ? rig::BodySpec{} : rig::BodySpec::load(a->body);
    const std::vector<rig::BodyPose> poses = rig::select_poses(body.shape, split_comma_list(a->poses));
    std::vector<Rig> rigs;
    std::set<std::string> names;
    for (const std::string& path : a->rigs) {
      rigs.push_back(Rig::load(path));
      if (!is_safe_name(rigs.back().name))
        throw InputError(path + ": name: '" + rigs.back().name + "' names a folder of the output: expected " +
                         kSafeNameRule);
      if (!names.insert(rigs.back().name).second)
        throw InputError(path + ": name: '" + rigs.back().name + "' is the name of another --rig (names must differ)");
    }
    if (a->scene.empty() && (a->clip != 0 || a->frame != 0)) throw InputError("--clip and --frame need --scene");
    const rig::CoverageWorld world =
        a->scene.empty() ? rig::CoverageWorld::flat_floor(body.head_height_m)
                         : rig::CoverageWorld::from_scene(sim::DataConfig::load(a->scene), a->clip, a->frame);
    if (fs::exists(a->out) && !a->force) throw InputError(a->out + ": exists (pass --force to replace it)");
    StagingDir staging(a->out, "rig-coverage");
    std::vector<rig::RigCoverage> all;
    std::vector<std::vector<std::string>> images;
    nlohmann::json j = {{"body", body.name}, {"world", world.name}, {"rigs", nlohmann::json::array()}};
    Progress progress("rig-coverage", rigs.size(), "rigs");
    for (const Rig& r : rigs) {
      all.push_back(rig::measure_rig_coverage(r, poses, world, opt));
      fs::create_directories(staging.path() / r.name);
      images.push_back(rig::write_coverage_images(all.back(), opt, staging.path() / r.name));
      j["rigs"].push_back(rig::coverage_json(all.back(), opt));
      progress.advance();
    }
    progress.finish();
    const render::Table figures = render::rig_coverage_table(j, "coverage.json"),
                        overlaps = render::rig_overlaps_table(j, "coverage.json");
    write_file_atomically(staging.path() / "coverage.json", j.dump(1) + "\n");
    for (const render::Table* t : {&figures, &overlaps}) {
      write_file_atomically(staging.path() / "tables" / (t->id + ".md"), t->markdown());
      write_file_atomically(staging.path() / "tables" / (t->id + ".csv"), t->csv());
    }
    write_file_atomically(staging.path() / "index.html", html_page(all, images, figures, overlaps, world.name));
    staging.commit();
    if (ctx.verbose)
      for (const auto& rc : all)
        for (const auto& p : rc.poses)
          std::fprintf(stderr, "%s %s: %.2f s\n", rc.rig.c_str(), p.pose.c_str(), p.seconds);
    std::cout << (fs::path(a->out) / "index.html").string() << "\n";
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
