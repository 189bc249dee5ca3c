// The hocc CLI as a user meets it: help, exit statuses, one-line errors naming file and field.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/occupancy.h"
#include "common/cli_util.h"
#include "data/dataset.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

using Result = test::CliResult;
using test::sh;

Result run(const std::string& args) { return sh(hocc::test::hocc_exe() + " " + args + " 2>&1"); }

fs::path temp(const std::string& tag) { return test::cli_temp(tag); }

fs::path tiny_dataset(const std::string& tag) { return test::tiny_cli_dataset(temp(tag)); }

int count_lines(const std::string& s) {
  int n = 0;
  for (char ch : s) n += ch == '\n';
  return n;
}

}  // namespace

TEST(Cli, HelpListsCommands) {
  const Result r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("info"), std::string::npos);
  EXPECT_NE(r.output.find("run"), std::string::npos);
  EXPECT_EQ(run("info --help").status, 0);
  EXPECT_EQ(run("run --help").status, 0);
}

TEST(Cli, UnknownCommandOrOptionIsStatus2) {
  EXPECT_EQ(run("no-such-command").status, 2);
  EXPECT_EQ(run("info --no-such-flag x").status, 2);
}

TEST(Cli, InfoSummarisesAndValidates) {
  const fs::path d = tiny_dataset("info");
  const Result r = run("info " + d.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("clips       1, frames 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("valid       every file"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(Cli, InfoOnBrokenDatasetNamesTheFileInOneLine) {
  const fs::path d = tiny_dataset("broken");
  fs::remove(d / "c0" / "000001" / "boxes.json");
  const Result r = run("info " + d.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("c0/000001/boxes.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("hocc: error:"), std::string::npos) << r.output;
  fs::remove_all(d);
  const Result m = run("info /nonexistent/dataset");
  EXPECT_EQ(m.status, 2);
  EXPECT_EQ(count_lines(m.output), 1) << m.output;
}

TEST(Cli, RunRejectsBadExperimentConfigs) {
  const fs::path dir = temp("runcfg");
  fs::create_directories(dir);
  write_file_atomically(dir / "typo.yaml",
                        "name: x\nout_dir: " + (dir / "out").string() + "\nstages:\n  simulat: {}\n");
  Result r = run("run --config " + (dir / "typo.yaml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("stages.simulat: unknown stage"), std::string::npos) << r.output;
  write_file_atomically(dir / "bad.yaml", "name: [x\n");
  r = run("run --config " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("invalid YAML"), std::string::npos) << r.output;
  write_file_atomically(dir / "missing.yaml", "name: x\nout_dir: " + (dir / "out").string() +
                                                  "\nstages:\n  simulate: {config: /nope.yaml}\n");
  r = run("run --config " + (dir / "missing.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("/nope.yaml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a rejected config must leave nothing behind";
  fs::remove_all(dir);
}

// The main job's chain on a tiny dataset: every stage runs, the report is written, and a second
// run reuses every cached stage.
TEST(Cli, RunSmokeExperimentEndToEndThenFromCache) {
  const fs::path out = temp("smoke");
  const std::string cfg = hocc::test::source_dir() + "/configs/experiments/smoke.yaml";
  const std::string cmd = "cd " + hocc::test::source_dir() + " && " + hocc::test::hocc_exe() + " run --config " + cfg +
                          " --out-dir " + out.string() + " 2>&1";
  auto run_in_source = [&]() { return sh(cmd); };
  // --plan says what a run would do and writes nothing.
  const std::string plan_cmd = cmd.substr(0, cmd.size() - 5) + " --plan 2>&1";
  const Result planned = sh(plan_cmd);
  ASSERT_EQ(planned.status, 0) << planned.output;
  EXPECT_NE(planned.output.find("  train                          runs "), std::string::npos) << planned.output;
  EXPECT_NE(planned.output.find("0 cached (0.0 h when they ran), 6 to run (0 resume"), std::string::npos)
      << planned.output;
  EXPECT_FALSE(fs::exists(out)) << "--plan wrote its out dir";
  const Result first = run_in_source();
  ASSERT_EQ(first.status, 0) << first.output;
  const std::string last_line = first.output.substr(first.output.rfind('\n', first.output.size() - 2) + 1);
  const fs::path index = last_line.substr(0, last_line.size() - 1);
  EXPECT_EQ(index.filename(), "index.html") << first.output;
  EXPECT_TRUE(fs::exists(index)) << index;
  bool result_found = false;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("result-", 0) == 0 && e.path().extension() == ".json") {
      const std::string text = read_file(e.path());
      EXPECT_NE(text.find("\"mIoU\""), std::string::npos);
      EXPECT_NE(text.find("\"RayIoU\""), std::string::npos);
      result_found = true;
    }
  EXPECT_TRUE(result_found);
  const Result second = run_in_source();
  ASSERT_EQ(second.status, 0) << second.output;
  for (const char* st : {"simulate", "annotate", "train", "predict", "eval", "report"})
    EXPECT_NE(second.output.find(std::string("hocc run: ") + st), std::string::npos) << st;
  EXPECT_EQ(second.output.find("running:"), std::string::npos) << "second run re-ran a stage:\n" << second.output;
  const Result replanned = sh(plan_cmd);
  EXPECT_NE(replanned.output.find("  train                          cached "), std::string::npos) << replanned.output;
  EXPECT_NE(replanned.output.find(" cached ("), std::string::npos) << replanned.output;
  EXPECT_NE(replanned.output.find("h when they ran), 0 to run (0 resume"), std::string::npos) << replanned.output;

  // Same config and seed, two processes at once: the same weights, byte for byte. Side by side
  // and 12 steps long because that is how the thread races this guards against (parallel float
  // atomics in torch's CPU backward) changed the bytes when they were not switched off.
  fs::path data;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("data-", 0) == 0) data = e.path();
  ASSERT_FALSE(data.empty());
  const std::string model_cfg = hocc::test::source_dir() + "/configs/models/humanoidocc_small.yaml";
  auto train_cmd = [&](int k) {
    return hocc::test::hocc_exe() + " train --config " + model_cfg + " --data " + data.string() + " --out " +
           (out / ("det" + std::to_string(k))).string() + " --max-steps 12";
  };
  const Result both = sh("(" + train_cmd(0) + ") 2>&1 & (" + train_cmd(1) + ") 2>&1 & wait %1 && wait %2");
  ASSERT_EQ(both.status, 0) << both.output;
  std::string weights[2];
  for (int k = 0; k < 2; ++k) weights[k] = read_file(out / ("det" + std::to_string(k)) / "model.pt");
  EXPECT_FALSE(weights[0].empty());
  EXPECT_TRUE(weights[0] == weights[1]) << "two trainings with one seed gave different weights";

  // The regression gate, by hand and as a stage: the result against itself passes (exit 0); a
  // baseline 50 pp better makes it fail (exit 1) while the chain still writes the report, which
  // shows the failure, and prints its path last.
  fs::path result;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("result-", 0) == 0 && e.path().extension() == ".json") result = e.path();
  ASSERT_FALSE(result.empty());
  const std::string src = hocc::test::source_dir();
  const fs::path gate_cfg = out / "gate.yaml";
  write_file_atomically(gate_cfg,
                        "checks:\n  - metric: mIoU\n    max_drop_pp: 1\n  - metric: IoU/*\n    max_drop_pp: 5\n");
  Result g = run("gate --result " + result.string() + " --baseline " + result.string() + " --config " +
                 gate_cfg.string() + " --out " + (out / "g.json").string());
  EXPECT_EQ(g.status, 0) << g.output;
  EXPECT_NE(g.output.find("gate: PASS"), std::string::npos) << g.output;
  nlohmann::json better = nlohmann::json::parse(read_file(result));
  better["mIoU"] = better["mIoU"].get<double>() + 0.5;
  write_file_atomically(out / "better.json", better.dump());
  g = run("gate --result " + result.string() + " --baseline " + (out / "better.json").string() + " --config " +
          gate_cfg.string());
  EXPECT_EQ(g.status, 1) << g.output;
  EXPECT_NE(g.output.find("dropped 50.00 pp"), std::string::npos) << g.output;
  EXPECT_EQ(run("gate --result " + (out / "missing.json").string() + " --baseline " + result.string() + " --config " +
                gate_cfg.string())
                .status,
            2);

  // hocc compare: the result against itself differs by nothing and resolves nothing; its JSON is
  // written; a result with another metric configuration or a missing one is exit 2, nothing written.
  Result c = run("compare " + result.string() + " " + result.string() + "," + result.string() + " --out " +
                 (out / "cmp.json").string());
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("1 / 2 seeds"), std::string::npos) << c.output;
  const nlohmann::json cj = nlohmann::json::parse(read_file(out / "cmp.json"));
  EXPECT_EQ(cj["metrics"]["mIoU"]["diff"].get<double>(), 0.0);
  EXPECT_FALSE(cj["metrics"]["mIoU"]["resolved"].get<bool>());
  nlohmann::json other = nlohmann::json::parse(read_file(result));
  other["config"]["mask"] = "none";
  write_file_atomically(out / "other.json", other.dump());
  c = run("compare " + result.string() + " " + (out / "other.json").string() + " --out " +
          (out / "cmp2.json").string());
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find("metric configuration differs"), std::string::npos) << c.output;
  EXPECT_FALSE(fs::exists(out / "cmp2.json"));
  EXPECT_EQ(run("compare " + result.string() + " " + (out / "missing.json").string()).status, 2);

  std::string exp = read_file(src + "/configs/experiments/smoke.yaml");
  for (const char* c : {"configs/data/", "configs/models/"})
    for (size_t pos = 0; (pos = exp.find(c, pos)) != std::string::npos; pos += src.size() + 1 + std::strlen(c))
      exp.insert(pos, src + "/");
  const std::string gate_stage = "  gate:\n    config: " + gate_cfg.string() + "\n    baseline: BASELINE\n  report: {}";
  auto gated = [&](const fs::path& baseline) {
    std::string e = exp;
    std::string st = gate_stage;
    st.replace(st.find("BASELINE"), 8, baseline.string());
    e.replace(e.find("  report: {}"), 12, st);
    write_file_atomically(out / "gated.yaml", e);
    return sh(hocc::test::hocc_exe() + " run --config " + (out / "gated.yaml").string() + " --out-dir " + out.string() +
              " 2>&1");
  };
  const Result failing = gated(out / "better.json");
  EXPECT_EQ(failing.status, 1) << failing.output;
  EXPECT_NE(failing.output.find("hocc run: gate     FAILED"), std::string::npos) << failing.output;
  EXPECT_EQ(failing.output.find("hocc run: train    running"), std::string::npos) << "the gate re-ran training";
  const std::string fail_line = failing.output.substr(failing.output.rfind('\n', failing.output.size() - 2) + 1);
  const fs::path fail_index = fail_line.substr(0, fail_line.size() - 1);
  ASSERT_TRUE(fs::exists(fail_index)) << failing.output;
  const std::string fail_html = read_file(fail_index);
  EXPECT_NE(fail_html.find("<section id=\"gate\">"), std::string::npos);
  EXPECT_NE(fail_html.find("class=\"gate-fail\"><b>FAIL</b>: 1 of"), std::string::npos);
  const Result passing = gated(result);
  EXPECT_EQ(passing.status, 0) << passing.output;
  const std::string pass_line = passing.output.substr(passing.output.rfind('\n', passing.output.size() - 2) + 1);
  EXPECT_NE(read_file(pass_line.substr(0, pass_line.size() - 1)).find("class=\"gate-pass\"><b>PASS</b>"),
            std::string::npos)
      << passing.output;

  // Several models with an override and an ablation: the unchanged model is reused from the
  // cache, the variant is trained from a generated config, the report holds the ablation table.
  const std::string models_exp = "name: smoke_models\nstages:\n  simulate: {config: " + src +
                                 "/configs/data/home_smoke.yaml}\n"
                                 "  annotate: {poses: gt, fidelity: true, fidelity_stride: 4}\n  models:\n"
                                 "    - {name: humanoidocc_small, config: " +
                                 src +
                                 "/configs/models/humanoidocc_small.yaml, max_steps: 3}\n"
                                 "    - {name: lidar_only, config: " +
                                 src +
                                 "/configs/models/humanoidocc_small.yaml, max_steps: 3, main: false,\n"
                                 "       override: {network: {modality: lidar, painting: false}}}\n"
                                 "  predict: {split: val}\n  eval: {preset: humanoid}\n  report: {}\n"
                                 "ablations:\n  - {name: modality, variable: modality, runs: [RUNS]}\n";
  auto run_models = [&](const std::string& runs) {
    std::string e = models_exp;
    e.replace(e.find("RUNS"), 4, runs);
    write_file_atomically(out / "models.yaml", e);
    return sh(hocc::test::hocc_exe() + " run --config " + (out / "models.yaml").string() + " --out-dir " +
              out.string() + " 2>&1");
  };
  const Result typo = run_models("lidar_only, humanoidocc_smal");
  EXPECT_EQ(typo.status, 2) << typo.output;
  EXPECT_NE(typo.output.find("'humanoidocc_smal' is not the name of a model"), std::string::npos) << typo.output;
  EXPECT_FALSE(fs::exists(out / "configs")) << "a rejected experiment wrote a generated config";
  const Result multi = run_models("lidar_only, humanoidocc_small");
  ASSERT_EQ(multi.status, 0) << multi.output;
  EXPECT_NE(multi.output.find("hocc run: train[humanoidocc_small] cached"), std::string::npos) << multi.output;
  EXPECT_NE(multi.output.find("hocc run: train[lidar_only] running"), std::string::npos) << multi.output;
  fs::path generated;
  for (const auto& e : fs::directory_iterator(out / "configs")) generated = e.path();
  ASSERT_FALSE(generated.empty());
  EXPECT_EQ(generated.filename().string().rfind("lidar_only-", 0), 0u) << generated;
  EXPECT_NE(read_file(generated).find("modality: lidar"), std::string::npos);
  const std::string multi_line = multi.output.substr(multi.output.rfind('\n', multi.output.size() - 2) + 1);
  const fs::path multi_index = multi_line.substr(0, multi_line.size() - 1);
  ASSERT_TRUE(fs::exists(multi_index)) << multi.output;
  EXPECT_TRUE(fs::exists(multi_index.parent_path() / "tables" / "ablation_modality.md"));
  const std::string abl = read_file(multi_index.parent_path() / "tables" / "ablation_modality.md");
  EXPECT_NE(abl.find("lidar"), std::string::npos) << abl;
  EXPECT_NE(abl.find("camera+lidar"), std::string::npos) << abl;
  fs::remove_all(out);
}

// Fidelity rebuilds the scenes from the dataset's provenance: a dataset made by another simulator
// version is refused before any label is rewritten (exit 2, one line naming the field), unless
// --allow-provenance-mismatch; a bad --fidelity-stride is refused before anything is written too.
TEST(Cli, AnnotateFidelityChecksProvenanceBeforeWriting) {
  const fs::path out = temp("provenance");
  const fs::path data = out / "data";
  const std::string src = hocc::test::source_dir();
  Result s = run("simulate --config " + src + "/configs/data/home_smoke.yaml --out " + data.string());
  ASSERT_EQ(s.status, 0) << s.output;
  const std::string meta = read_file(data / "dataset.yaml");
  ASSERT_NE(meta.find("simulator_version: "), std::string::npos) << meta;
  ASSERT_NE(meta.find("hocc_commit: "), std::string::npos);
  Result a = run("annotate --data " + data.string());
  ASSERT_EQ(a.status, 0) << a.output;
  const fs::path labels = data / "train_0000" / "000000" / "labels.npz";
  const std::string before = read_file(labels);
  const auto t0 = fs::last_write_time(labels);

  Result z =
      run("annotate --data " + data.string() + " --fidelity " + (out / "f.json").string() + " --fidelity-stride 0");
  EXPECT_EQ(z.status, 2) << z.output;
  EXPECT_NE(z.output.find("--fidelity-stride"), std::string::npos) << z.output;

  std::string tampered = meta;
  const size_t at = tampered.find("simulator_version: ") + std::strlen("simulator_version: ");
  tampered.replace(at, tampered.find('\n', at) - at, "0000000000000000");
  write_file_atomically(data / "dataset.yaml", tampered);
  Result m = run("annotate --data " + data.string() + " --fidelity " + (out / "f.json").string());
  EXPECT_EQ(m.status, 2) << m.output;
  EXPECT_NE(m.output.find("provenance.simulator_version"), std::string::npos) << m.output;
  EXPECT_EQ(std::count(m.output.begin(), m.output.end(), '\n'), 1) << m.output;
  EXPECT_FALSE(fs::exists(out / "f.json"));
  EXPECT_EQ(fs::last_write_time(labels), t0) << "labels were rewritten before the refusal";
  EXPECT_EQ(read_file(labels), before);

  Result ok = run("annotate --data " + data.string() + " --fidelity " + (out / "f.json").string() +
                  " --fidelity-stride 4 --allow-provenance-mismatch");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_TRUE(fs::exists(out / "f.json"));
  fs::remove_all(out);
}

// Two rigs side by side in one pose: the figures for both (and the bare rig as the reference),
// the table a row per rig and pose, the images, and the same bytes when run again.
TEST(Cli, RigCoverageComparesRigsAndWritesItsPage) {
  const fs::path out = temp("rig_coverage");
  fs::remove_all(out);
  const std::string rigs = hocc::test::source_dir() + "/configs/rig/";
  const std::string args = "rig-coverage --rig " + rigs + "humanoid_head.yaml --rig " + rigs +
                           "humanoid_chest.yaml --poses carry --threads 2 --out " + (out / "cov").string();
  const Result r = run(args);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find((out / "cov" / "index.html").string()), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read_file(out / "cov" / "coverage.json"));
  ASSERT_EQ(j["rigs"].size(), 2u);
  EXPECT_EQ(j["rigs"][1]["rig"], "humanoid_chest");
  ASSERT_EQ(j["rigs"][1]["poses"].size(), 2u);
  EXPECT_EQ(j["rigs"][1]["poses"][1]["pose"], "carry");
  // On the chest the carried box hides a third of the front camera's image; on the head far less.
  const auto front_body = [&](int rig) {
    return j["rigs"][rig]["poses"][1]["cameras"][0]["body_pixels"].get<double>();
  };
  EXPECT_GT(front_body(1), 0.2);
  EXPECT_LT(front_body(0), 0.05);
  const std::string md = read_file(out / "cov" / "tables" / "rig_coverage.md");
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 2 + 2 + 4) << md;  // title, blank, header, rule, 4 rows
  for (const char* f : {"tables/rig_overlaps.md", "tables/rig_coverage.csv", "humanoid_chest/carry_floor.png",
                        "humanoid_head/footprints.png"})
    EXPECT_TRUE(fs::exists(out / "cov" / f)) << f;
  EXPECT_NE(read_file(out / "cov" / "index.html").find("humanoid_chest/carry_floor.png"), std::string::npos);
  EXPECT_EQ(run(args).status, 2);  // exists
  const std::string before = read_file(out / "cov" / "coverage.json");
  ASSERT_EQ(run(args + " --force").status, 0);
  EXPECT_EQ(read_file(out / "cov" / "coverage.json"), before);
  fs::remove_all(out);
}

// Bare label files against a prediction: the error views count over the LiDAR and camera masks
// (a frame whose camera mask is empty is still scored over what the LiDAR saw) and say so.
TEST(Cli, RenderLabelsAgainstPredCountsOverBothMasks) {
  const fs::path dir = temp("render_pred");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const GridSpec grid = GridSpec::humanoid();
  OccupancyFrame gt = OccupancyFrame::empty(grid, 0);
  OccupancyFrame pred = gt;
  pred.mask_camera.clear();
  pred.mask_lidar.clear();
  int n = 0;
  for (int x = 100; x < 110; ++x)
    for (int y = 100; y < 110; ++y, ++n) {
      const size_t v = grid.flat(x, y, 0);
      gt.semantics[v] = 5;                // floor
      gt.mask_lidar[v] = 1;               // seen by the LiDAR only: the camera mask stays empty
      pred.semantics[v] = n % 2 ? 5 : 6;  // half floor, half wall
    }
  write_occupancy(dir / "gt.npz", gt);
  write_occupancy(dir / "pred.npz", pred);
  const Result r = run("render --labels " + (dir / "gt.npz").string() + " --pred " + (dir / "pred.npz").string() +
                       " --view bev --width 64 --height 48 --out " + (dir / "img").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("errors over the observed voxels (100, in the LiDAR or camera mask): TP 50, FP 0, FN 0, "
                          "wrong class 50"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("inside the camera mask (0 voxels)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nearly empty"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "img" / "gt_comparison_bev.png"));
  fs::remove_all(dir);
}
