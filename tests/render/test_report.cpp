// The HTML report: tables hold the numbers of the result JSON files, bad input leaves nothing
// behind, and the page works in headless Chromium (no console errors, images load, charts draw).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "render/panels.h"
#include "render/report.h"
#include "render/report_index.h"
#include "render/report_viewer.h"
#include "common/scored_results.h"
#ifdef HOCC_RENDER_HAS_DATA
#include "common/cli_util.h"
#include "core/rig.h"
#include "data/dataset.h"
#include "common/paths.h"
#endif

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render {
namespace {

const std::vector<std::string> kNames = {"free",    "pedestrian", "robot", "chair", "table", "sofa",     "bed",
                                         "cabinet", "door",       "wall",  "floor", "plant", "appliance"};

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("hocc_report_test_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A result document shaped like `hocc eval`'s RESULT.json (docs/METRICS.md), values from `seed`.
json make_result(unsigned seed, bool with_ci) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.8);
  json r;
  r["format"] = "hocc-metrics-result/1";
  r["preset"] = "humanoid";
  std::vector<int> ev;
  for (int i = 1; i <= 12; ++i) ev.push_back(i);
  r["config"] = {{"preset", "humanoid"}, {"classes", {{"names", kNames}, {"free_id", 0}, {"evaluated", ev}}}};
  r["frames"] = {{"evaluated", 40}, {"skipped", 0}, {"clips", 4}};
  json iou = json::object(), prec = json::object(), rec = json::object();
  double sum = 0;
  for (size_t i = 0; i < kNames.size(); ++i) {
    const double v = u(rng);
    iou[kNames[i]] = v;
    prec[kNames[i]] = u(rng);
    rec[kNames[i]] = u(rng);
    if (i) sum += v;
  }
  iou["sofa"] = nullptr;  // a class absent from GT and prediction
  sum -= 0;               // (the mean below is a given number, not recomputed from IoU)
  r["IoU"] = iou;
  r["precision"] = prec;
  r["recall"] = rec;
  r["mIoU"] = u(rng);
  r["geometric_IoU"] = u(rng);
  r["RayIoU"] = u(rng);
  r["RayIoU@1"] = u(rng);
  r["RayIoU@2"] = u(rng);
  r["RayIoU@4"] = u(rng);
  r["bands"] = {{"0-2m", {{"mIoU", u(rng)}, {"RayIoU", u(rng)}}},
                {"2-5m", {{"mIoU", u(rng)}, {"RayIoU", u(rng)}}},
                {"5-10m", {{"mIoU", u(rng)}, {"RayIoU", u(rng)}}}};
  if (with_ci) {
    const double m = r["mIoU"], ray = r["RayIoU"];
    r["ci95"] = {{"mIoU", {m - 0.02, m + 0.03}}, {"RayIoU", {ray - 0.025, ray + 0.02}}, {"clips", 4}};
  } else {
    r["ci95"] = {{"mIoU", nullptr}, {"note", "needs at least 2 clips"}};
  }
  if (with_ci)
    r["RayPQ"] = 0.5 * r["mIoU"].get<double>();  // ground truth with instances (no draw: the
                                                 // other numbers stay those of the goldens)
  return r;
}

void write_json(const fs::path& p, const json& j) { write_file_atomically(p, j.dump(2)); }

struct Fixture {
  TempDir dir;
  std::vector<json> results;
  fs::path manifest;

  Fixture() {
    const fs::path d = dir.path;
    const std::vector<std::tuple<std::string, std::string, std::string, int, double>> runs = {
        {"bevdet", "BEVDet", "camera", 1, 48.2},
        {"fbocc", "FB-Occ", "camera", 4, 61.0},
        {"bevfusion", "BEVFusion", "camera+lidar", 1, 70.5},
        {"humanoidocc", "HumanoidOcc", "camera+lidar", 4, 55.3},
        {"hocc_f1", "HumanoidOcc", "camera+lidar", 1, 55.3},
        {"hocc_f2", "HumanoidOcc", "camera+lidar", 2, 55.3}};
    json mruns = json::array();
    for (size_t i = 0; i < runs.size(); ++i) {
      const auto& [name, method, modality, frames, params] = runs[i];
      results.push_back(make_result(unsigned(11 + i), i % 2 == 0));
      write_json(d / name / "RESULT.json", results.back());
      json r = {{"name", name},
                {"method", method},
                {"modality", modality},
                {"frames", frames},
                {"params_m", params},
                {"result", name + "/RESULT.json"},
                {"seed", 0},
                {"timings_s", {{"train", 100.0 + i}, {"predict", 4.5}, {"eval", 2.25}}}};
      if (i >= 4) r["main"] = false;
      mruns.push_back(r);
    }
    write_file_atomically(d / "humanoidocc" / "loss.csv",
                          "step,loss_total,loss_occ\n0,3.2,2.9\n10,2.1,1.8\n20,1.5,1.3\n");
    mruns[3]["loss_log"] = "humanoidocc/loss.csv";
    write_file_atomically(d / "configs" / "humanoidocc.yaml", "model: humanoidocc\nbackbone: resnet18\n");
    mruns[3]["config"] = "configs/humanoidocc.yaml";
    // Fidelity as `hocc annotate --fidelity` writes it (two clips, two classes, fewer counts).
    const auto fid = [](double miou, double geo, double in_mask) {
      return json{
          {"frames", 2},
          {"all_voxels",
           {{"miou", miou},
            {"geometric_iou", geo},
            {"classes", {{"floor", {{"iou", 0.9}}}, {"wall", {{"iou", 0.25}}}}}}},
          {"mask_camera", {{"miou", in_mask}, {"geometric_iou", 0.5}, {"classes", {{"floor", {{"iou", 0.95}}}}}}},
          {"never_observed", 0.8},
          {"visibility",
           {{"mask_camera", {{"recall", 0.75}, {"precision", 0.92}}},
            {"mask_lidar", {{"recall", 0.97}, {"precision", 0.96}}}}}};
    };
    write_json(d / "fidelity.json",
               {{"dataset", "home_quick"},
                {"poses", "gt"},
                {"frame_stride", 24},
                {"sample_spacing_m", 0.02},
                {"all", fid(0.185, 0.149, 0.615)},
                {"clips", {{"train_0000", fid(0.142, 0.103, 0.598)}, {"val_0000", fid(0.2, 0.2, 0.6)}}}});
    // A `hocc rig-coverage` output of one rig in one pose (its JSON's layout, two small images).
    const json pose = {
        {"pose", "none"},
        {"grid",
         {{"camera", 0.995},
          {"camera2", 0.95},
          {"lidar", 0.56},
          {"both", 0.55},
          {"lost_camera", 0.0},
          {"lost_lidar", 0.0}}},
        {"floor",
         {{{"radius_m", 2.0},
           {"camera", 0.43},
           {"lidar", 0.66},
           {"both", 0.3},
           {"either", 0.8},
           {"lost_camera", 0.0}}}},
        {"camera_floor_min_m", 1.49},
        {"lidar_floor_min_m", 1.23},
        {"lidar_beams_on_body", 0.0},
        {"cameras",
         {{{"name", "front"}, {"grid", 0.3}, {"floor", 0.1}, {"body_pixels", 0.0}, {"floor_min_m", nullptr}}}}};
    write_json(
        d / "cov" / "coverage.json",
        {{"body", "humanoid"},
         {"world", "flat floor"},
         {"rigs",
          {{{"rig", "r1"},
            {"world", "flat floor"},
            {"poses", {pose}},
            {"overlaps",
             {{{"a", "front"}, {"b", "left"}, {"horizon_deg", 58.0}, {"share_a", 0.505}, {"center_row_px", 472}}}}}}}});
    for (const char* f : {"none_floor.png", "footprints.png"})
      write_png(d / "cov" / "r1" / f, cv::Mat(16, 16, CV_8UC3, cv::Scalar(30, 120, 200)));
    // A bare ground truth / prediction pair on the humanoid grid for the gallery.
    const GridSpec g = GridSpec::humanoid();
    OccupancyFrame gt = OccupancyFrame::empty(g, 0), pr;
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j) gt.semantics[g.flat(i, j, 0)] = 10;
    for (int i = 80; i < 110; ++i)
      for (int j = 90; j < 120; ++j)
        for (int k = 1; k < 8; ++k) gt.semantics[g.flat(i, j, k)] = 4;
    pr = gt;
    pr.mask_camera.clear();
    pr.mask_lidar.clear();
    for (int i = 84; i < 114; ++i)
      for (int j = 90; j < 120; ++j)
        for (int k = 1; k < 8; ++k) pr.semantics[g.flat(i, j, k)] = (i < 110 ? 4 : 5);
    gt.mask_camera.assign(g.num_voxels(), 1);
    write_occupancy(d / "gallery" / "gt.npz", gt);
    write_occupancy(d / "gallery" / "pred.npz", pr);
    json m = {
        {"format", "hocc-report-manifest/1"},
        {"title", "Test report"},
        {"description", "fixture"},
        {"runs", mruns},
        {"ablations",
         {{{"name", "frames"},
           {"title", "Temporal frames"},
           {"variable", "frames"},
           {"runs", {"hocc_f1", "hocc_f2", "humanoidocc"}}}}},
        {"fidelity", "fidelity.json"},
        {"rig_coverage", "cov"},
        {"gallery", {{"frames", {{{"title", "bare pair"}, {"gt", "gallery/gt.npz"}, {"pred", "gallery/pred.npz"}}}}}},
        {"provenance",
         {{"git_commit", "0123abcd"},
          {"seed", 0},
          {"machine", "ci box"},
          {"command", "hocc run"},
          {"configs", {"configs/humanoidocc.yaml"}},
          {"timings_s", {{"simulate", 12.5}, {"annotate", 30}}}}}};
    manifest = d / "manifest.json";
    write_json(manifest, m);
  }
};

std::string slurp(const fs::path& p) { return read_file(p); }

TEST(ReportTable, BestPerColumnAndFormats) {
  Table t;
  t.id = "t";
  t.title = "T";
  t.header = {"name", "a", "b"};
  t.best = {0, 1, -1};
  t.rows = {{{"x", NAN, false}, {"1.00", 1, false}, {"5", 5, false}},
            {{"y, z", NAN, false}, {"2.00", 2, false}, {"-", NAN, false}},
            {{"w", NAN, false}, {"2.00", 2, false}, {"3", 3, false}}};
  t.mark_best();
  EXPECT_FALSE(t.rows[0][1].best);
  EXPECT_TRUE(t.rows[1][1].best);  // ties are all best
  EXPECT_TRUE(t.rows[2][1].best);
  EXPECT_TRUE(t.rows[2][2].best);  // smallest wins in a -1 column
  EXPECT_NE(t.markdown().find("| w | **2.00** | **3** |"), std::string::npos) << t.markdown();
  EXPECT_NE(t.csv().find("\"y, z\",2.00,\r\n"), std::string::npos) << t.csv();
  EXPECT_NE(t.html().find("<td class=\"best num\">2.00</td>"), std::string::npos);
  EXPECT_EQ(format_percent(0.35451), "35.45");
  EXPECT_EQ(format_percent(NAN), "-");
}

TEST(Report, TablesHoldTheResultNumbers) {
  Fixture f;
  const fs::path out = f.dir.path / "report";
  const ReportSummary s = write_report({f.manifest, out, false, 480, 270});
  EXPECT_EQ(s.runs, 6u);
  EXPECT_GE(s.charts, 5u);
  EXPECT_GE(s.images, 2u);
  const std::string html = slurp(out / "index.html");
  const std::string md = slurp(out / "tables" / "main.md");
  const std::string csv = slurp(out / "tables" / "main.csv");
  for (size_t i = 0; i < 4; ++i) {
    const json& r = f.results[i];
    for (const char* k : {"mIoU", "RayIoU", "RayIoU@1", "RayIoU@2", "RayIoU@4"}) {
      const std::string v = format_percent(r[k].get<double>());
      EXPECT_NE(html.find(">" + v + "</td>"), std::string::npos) << k << " " << v;
      EXPECT_NE(md.find(v), std::string::npos) << k;
      EXPECT_NE(csv.find("," + v + ","), std::string::npos) << k;
    }
    for (const char* c : {"pedestrian", "wall", "appliance"})
      EXPECT_NE(csv.find(format_percent(r["IoU"][c].get<double>())), std::string::npos) << c;
  }
  // The main table's header has the per-class columns and the best mIoU is highlighted.
  EXPECT_NE(csv.find("Method,Run,Modality,Frames,Params (M),mIoU,RayIoU,RayIoU@1,RayIoU@2,RayIoU@4"), std::string::npos)
      << csv;
  double best = 0;
  for (size_t i = 0; i < 4; ++i) best = std::max(best, f.results[i]["mIoU"].get<double>());
  EXPECT_NE(html.find("<td class=\"best num\">" + format_percent(best) + "</td>"), std::string::npos);
  EXPECT_NE(md.find("**" + format_percent(best) + "**"), std::string::npos);
  // Runs outside the main table appear in their ablation only.
  EXPECT_EQ(csv.find("hocc_f1"), std::string::npos);
  const std::string abl = slurp(out / "tables" / "ablation_frames.csv");
  EXPECT_NE(abl.find(format_percent(f.results[4]["mIoU"].get<double>())), std::string::npos);
  for (const char* t : {"distance_bands", "precision_recall", "fidelity", "provenance", "timings"}) {
    EXPECT_TRUE(fs::exists(out / "tables" / (std::string(t) + ".md"))) << t;
    EXPECT_TRUE(fs::exists(out / "tables" / (std::string(t) + ".csv"))) << t;
  }
  // Fidelity: one compact table (all clips, then each), the classes folded away, the raw file linked.
  const std::string fid_csv = slurp(out / "tables" / "fidelity.csv");
  EXPECT_NE(fid_csv.find("all,2,18.50,14.90,61.50,50.00,80.00,75.00,92.00,97.00,96.00"), std::string::npos) << fid_csv;
  EXPECT_NE(fid_csv.find("train_0000,2,14.20,10.30,59.80"), std::string::npos) << fid_csv;
  EXPECT_EQ(std::count(fid_csv.begin(), fid_csv.end(), '\n'), 4) << fid_csv;  // header, all, two clips
  EXPECT_NE(slurp(out / "tables" / "fidelity_classes.csv").find("wall,25.00,\r\n"), std::string::npos);
  EXPECT_NE(html.find("<details><summary>per class</summary>"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "provenance" / "fidelity.json"));
  // Sensor coverage: its two tables and the rig's images beside the page.
  EXPECT_NE(slurp(out / "tables" / "rig_coverage.csv").find("r1,none,99.50,95.00,56.00,55.00,43.00,66.00,1.49,1.23"),
            std::string::npos)
      << slurp(out / "tables" / "rig_coverage.csv");
  EXPECT_NE(slurp(out / "tables" / "rig_overlaps.csv").find("r1,front,left,58.0,50.50,472"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "img" / "rig_r1_footprints.png"));
  EXPECT_NE(html.find("<a href=\"#rig\">Sensor coverage</a>"), std::string::npos);
  EXPECT_NE(slurp(out / "tables" / "provenance.csv").find("0123abcd"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "assets" / "vega-lite.min.js"));
  EXPECT_TRUE(fs::exists(out / "provenance" / "manifest.json"));
  // Self-contained: no reference to the network.
  EXPECT_EQ(std::regex_search(html, std::regex(R"((src|href)=\"(https?:)?//)")), false);
  // Deterministic: the same input gives the same page.
  const fs::path out2 = f.dir.path / "report2";
  write_report({f.manifest, out2, false, 480, 270});
  EXPECT_EQ(html, slurp(out2 / "index.html"));
}

TEST(Report, ReferenceRowsFlagLearnedRowsBelowThemAndValCurvesDraw) {
  Fixture f;
  json m = json::parse(slurp(f.manifest));
  // bevdet becomes a reference with numbers above humanoidocc's on every metric; fbocc far below.
  json ref = f.results[0], low = f.results[1];
  for (const char* k : {"mIoU", "RayIoU", "geometric_IoU"}) {
    ref[k] = f.results[3][k].get<double>() + 0.01;
    low[k] = 0.0;
  }
  write_json(f.dir.path / "bevdet" / "RESULT.json", ref);
  write_json(f.dir.path / "fbocc" / "RESULT.json", low);
  m["runs"][0]["reference"] = true;
  m["runs"][1]["reference"] = true;
  write_file_atomically(
      f.dir.path / "humanoidocc" / "metrics.csv",
      "step,mIoU,geometric_IoU,RayIoU,frames,seconds\n100,0.1,0.5,0.08,24,9.5\n200,0.2,0.6,nan,24,9.1\n");
  m["runs"][3]["val_log"] = "humanoidocc/metrics.csv";
  write_json(f.manifest, m);
  const fs::path out = f.dir.path / "report_refs";
  write_report({f.manifest, out, false, 320, 180});
  const std::string csv = slurp(out / "tables" / "main.csv");
  EXPECT_NE(csv.find("vs references"), std::string::npos) << csv;
  EXPECT_NE(csv.find("BELOW: mIoU of bevdet, RayIoU of bevdet, geometric_IoU of bevdet"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",reference,"), std::string::npos) << csv;
  const std::string html = slurp(out / "index.html");
  EXPECT_NE(html.find("Validation metrics during training"), std::string::npos);
  // The loss chart plots losses only: no epoch / lr / seconds panels.
  EXPECT_EQ(html.find("\"series\":\"epoch\""), std::string::npos);
}

// Differences with paired intervals: a clearly worse run is resolved on every metric, a copy of
// the reference on none, and a run scored on other clips says it does not pair.
TEST(Report, DifferenceTablesResolveAClearGapAndNotACopy) {
  TempDir dir;
  const metrics::MetricConfig c = test::tiny_metric_config();
  const json good = test::scored_result(c, 5, test::wrong_at_rate(5, 1));
  const json bad = test::scored_result(c, 5, test::wrong_at_rate(40, 2));
  const json other = test::scored_result(c, 5, test::wrong_at_rate(5, 1), "train_");
  json runs = json::array();
  for (const auto& [name, method, r] :
       std::vector<std::tuple<std::string, std::string, json>>{{"hocc", "HumanoidOcc", good},
                                                               {"worse", "BEVDet", bad},
                                                               {"copy", "BEVDet", good},
                                                               {"elsewhere", "BEVDet", other}}) {
    write_json(dir.path / (name + ".json"), r);
    runs.push_back({{"name", name}, {"method", method}, {"modality", "camera"}, {"result", name + ".json"}});
  }
  const fs::path manifest = dir.path / "manifest.json";
  write_json(manifest,
             {{"format", "hocc-report-manifest/1"},
              {"runs", runs},
              {"ablations", {{{"name", "x"}, {"title", "X"}, {"variable", "method"}, {"runs", {"copy", "worse"}}}}}});
  const fs::path out = dir.path / "report";
  write_report({manifest, out, false, 320, 180});
  const std::string csv = slurp(out / "tables" / "main_differences.csv");
  EXPECT_NE(csv.find("worse,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\"mIoU, RayIoU, geometric_IoU\""), std::string::npos) << csv;
  EXPECT_NE(
      csv.find("copy,\"+0.00 [+0.00, +0.00]\",0.50,\"+0.00 [+0.00, +0.00]\",0.50,\"+0.00 [+0.00, +0.00]\",0.50,none"),
      std::string::npos)
      << csv;
  EXPECT_NE(csv.find("not paired"), std::string::npos) << csv;
  EXPECT_NE(csv.find("clips differ"), std::string::npos) << csv;
  // The ablation's rows against its first row.
  const std::string abl = slurp(out / "tables" / "ablation_x_differences.csv");
  EXPECT_NE(abl.find("worse,\"-"), std::string::npos) << abl;
  EXPECT_EQ(abl.find("copy,"), std::string::npos) << abl;
}

// The findings section: a claimed ordering holds, is reversed or is unresolved by the paired
// interval, and one whose runs do not pair is not measured.
TEST(Report, FindingsHoldAreReversedOrUnresolved) {
  TempDir dir;
  const metrics::MetricConfig c = test::tiny_metric_config();
  json runs = json::array();
  for (const auto& [name, r] : std::vector<std::pair<std::string, json>>{
           {"good", test::scored_result(c, 5, test::wrong_at_rate(5, 1))},
           {"bad", test::scored_result(c, 5, test::wrong_at_rate(40, 2))},
           {"copy", test::scored_result(c, 5, test::wrong_at_rate(5, 1))},
           {"elsewhere", test::scored_result(c, 5, test::wrong_at_rate(5, 1), "train_")}}) {
    write_json(dir.path / (name + ".json"), r);
    runs.push_back({{"name", name}, {"result", name + ".json"}});
  }
  auto finding = [](const char* claim, const char* better, const char* worse) {
    return json{{"claim", claim}, {"better", better}, {"worse", worse}, {"metrics", {"mIoU"}}, {"report", "1 / 2"}};
  };
  const fs::path manifest = dir.path / "manifest.json";
  write_json(manifest,
             {{"format", "hocc-report-manifest/1"},
              {"runs", runs},
              {"findings",
               {finding("good beats bad", "good", "bad"), finding("bad beats good", "bad", "good"),
                finding("copy beats good", "copy", "good"), finding("elsewhere beats bad", "elsewhere", "bad")}}});
  const fs::path out = dir.path / "report";
  write_report({manifest, out, false, 320, 180});
  const std::string csv = slurp(out / "tables" / "findings.csv");
  auto verdict = [&](const std::string& claim) {
    const size_t at = csv.find(claim);
    if (at == std::string::npos) return std::string("(missing)");
    const size_t eol = csv.find("\r\n", at);  // RFC 4180 line ends
    const std::string line = csv.substr(at, eol - at);
    return line.substr(line.rfind(',') + 1);
  };
  EXPECT_EQ(verdict("good beats bad"), "holds") << csv;
  EXPECT_EQ(verdict("bad beats good"), "reversed") << csv;
  EXPECT_EQ(verdict("copy beats good"), "unresolved") << csv;
  EXPECT_NE(verdict("elsewhere beats bad").find("not measured"), std::string::npos) << csv;
  const std::string html = slurp(out / "index.html");
  EXPECT_NE(html.find("1 hold, 1 reversed, 2 unresolved"), std::string::npos);
  EXPECT_NE(html.find("href=\"#findings\""), std::string::npos);
  // The summary at the top repeats the count, before the benchmark table.
  const size_t summary = html.find("<section id=\"summary\">");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_LT(summary, html.find("<section id=\"benchmark\">"));
  EXPECT_NE(html.find("Findings</a>: Of 4 checks", summary), std::string::npos);
  // A finding naming an unknown run is an error naming it, and no report is left.
  write_json(manifest,
             {{"format", "hocc-report-manifest/1"}, {"runs", runs}, {"findings", {finding("x", "good", "nope")}}});
  try {
    write_report({manifest, dir.path / "report2", false, 320, 180});
    ADD_FAILURE() << "accepted an unknown run";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("findings[0]: 'nope' is not the name of a run"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path / "report2"));
}

// A row of several seeds shows their mean and spread, and its differences pool the seeds.
TEST(Report, SeededRowsShowTheirMeanAndSpread) {
  TempDir dir;
  const metrics::MetricConfig c = test::tiny_metric_config();
  const json s0 = test::scored_result(c, 5, test::wrong_at_rate(5, 1));
  const json s1 = test::scored_result(c, 5, test::wrong_at_rate(9, 4));
  const json bad = test::scored_result(c, 5, test::wrong_at_rate(40, 2));
  write_json(dir.path / "s0.json", s0);
  write_json(dir.path / "s1.json", s1);
  write_json(dir.path / "bad.json", bad);
  const json runs = json::array(
      {{{"name", "hocc"},
        {"method", "HumanoidOcc"},
        {"result", "s0.json"},
        {"seed_results",
         {{{"seed", 0}, {"result", "s0.json"}}, {{"seed", 1}, {"name", "hocc-s1"}, {"result", "s1.json"}}}}},
       {{"name", "worse"}, {"method", "BEVDet"}, {"result", "bad.json"}}});
  const fs::path manifest = dir.path / "manifest.json";
  write_json(manifest, {{"format", "hocc-report-manifest/1"}, {"runs", runs}});
  const fs::path out = dir.path / "report";
  write_report({manifest, out, false, 320, 180});
  const std::string csv = slurp(out / "tables" / "main.csv");
  const double mean = 50 * (s0["mIoU"].get<double>() + s1["mIoU"].get<double>());
  char want[32];
  std::snprintf(want, sizeof want, ",%.2f,", mean);
  EXPECT_NE(csv.find(want), std::string::npos) << want << "\n" << csv;
  EXPECT_NE(csv.find("seeds: sd of mIoU / RayIoU (pp)"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",2: "), std::string::npos) << csv;
  EXPECT_NE(csv.find(",1,"), std::string::npos) << csv;  // the one-seed row
  const std::string diff = slurp(out / "tables" / "main_differences.csv");
  EXPECT_NE(diff.find("worse,"), std::string::npos) << diff;
  EXPECT_NE(diff.find("mIoU, RayIoU, geometric_IoU"), std::string::npos) << diff;
  // A seed result that is missing is an error naming it, and no report is left.
  json broken = runs;
  broken[0]["seed_results"][1]["result"] = "nope.json";
  write_json(manifest, {{"format", "hocc-report-manifest/1"}, {"runs", broken}});
  const fs::path out2 = dir.path / "report2";
  try {
    write_report({manifest, out2, false, 320, 180});
    ADD_FAILURE() << "accepted a missing seed result";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed_results[1]"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out2));
}

// The text files of a report (index.html, tables, provenance) as one document, in path order, with
// what depends on the machine or the temporary folder replaced by placeholders.
std::string report_text(const fs::path& out, const fs::path& tmp) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string rel = fs::relative(e.path(), out).generic_string();
    if (e.is_regular_file() && rel.rfind("assets/", 0) != 0 && rel.rfind("img/", 0) != 0) files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& rel : files) all += "==== " + rel.generic_string() + "\n" + slurp(out / rel) + "\n";
  for (size_t p = 0; (p = all.find(tmp.string(), p)) != std::string::npos;)
    all.replace(p, tmp.string().size(), "<DIR>");
  // The report's own machine (provenance) is this computer's.
  all = std::regex_replace(all, std::regex(R"((<td>machine \(report\)</td><td>)[^<]*)"), "$1<MACHINE>");
  all = std::regex_replace(all, std::regex(R"((\| machine \(report\) \| )[^|\n]*)"), "$1<MACHINE> ");
  all = std::regex_replace(all, std::regex(R"((machine \(report\),)[^\r\n]*)"), "$1<MACHINE>");
  return all;
}

// Compares `text` with tests/render/golden/<name>; HOCC_UPDATE_GOLDEN=1 rewrites the file instead.
void expect_matches_golden(const std::string& text, const std::string& name) {
  const fs::path golden = fs::path(hocc::test::source_dir()) / "tests" / "render" / "golden" / name;
  if (std::getenv("HOCC_UPDATE_GOLDEN")) write_file_atomically(golden, text);
  ASSERT_TRUE(fs::exists(golden)) << golden << " missing (HOCC_UPDATE_GOLDEN=1 writes it)";
  const std::string want = slurp(golden);
  if (text == want) return;
  size_t i = 0;
  while (i < text.size() && i < want.size() && text[i] == want[i]) ++i;
  FAIL() << "the report differs from " << golden << " at byte " << i
         << ":\n  got:  " << text.substr(i >= 80 ? i - 80 : 0, 240)
         << "\n  want: " << want.substr(i >= 80 ? i - 80 : 0, 240);
}

// The same inputs give the same page as when the golden file was written: tables, chart specs,
// gallery markup, provenance and the gate, byte for byte. After an intended change of the page,
// HOCC_UPDATE_GOLDEN=1 rewrites tests/render/golden/report.txt (review its diff).
// The 3D viewer's layer encoding: (value, count) byte pairs, runs split at 255, then base64 with
// padding (worked by hand: 00 03 05 01 -> "AAMFAQ==", 00 FF 00 2D -> "AP8ALQ==").
TEST(ReportViewer, RunLengthBase64) {
  EXPECT_EQ(report::rle_base64({0, 0, 0, 5}), "AAMFAQ==");
  EXPECT_EQ(report::rle_base64(std::vector<uint8_t>(300, 0)), "AP8ALQ==");
  EXPECT_EQ(report::rle_base64({7}), "BwE=");
  EXPECT_EQ(report::rle_base64({1, 2, 3}), "AQECAQMB");
  EXPECT_EQ(report::rle_base64({}), "");
}

// Two reports under one folder (one of them two levels down) and an old report without runs.json:
// the leaderboard lists every run of both with its figures and a link; a malformed runs.json is an
// error naming the file and field, and then nothing is written.
TEST(ReportIndex, ListsEveryRunOfEveryReportAndChecksItsInput) {
  Fixture f;
  const fs::path dir = f.dir.path / "all";
  write_report({f.manifest, dir / "a", false, 160, 90});
  write_report({f.manifest, dir / "b" / "c" / "report", false, 160, 90});
  write_file_atomically(dir / "old" / "index.html", "<html></html>");
  json runs = json::parse(slurp(dir / "a" / "runs.json"));
  ASSERT_EQ(runs["format"], "hocc-report-runs/1");
  ASSERT_EQ(runs["runs"].size(), 6u);  // the main table's 4 and the ablation's 2 more
  EXPECT_EQ(runs["runs"][4]["main"], false);
  EXPECT_DOUBLE_EQ(runs["runs"][0]["mIoU"].get<double>(), f.results[0]["mIoU"].get<double>());
  EXPECT_DOUBLE_EQ(runs["runs"][0]["predict_s_per_frame"].get<double>(),
                   4.5 / f.results[0]["frames"]["evaluated"].get<double>());
  const IndexSummary s = write_report_index(dir);
  EXPECT_EQ(s.reports, 2u);
  EXPECT_EQ(s.runs, 12u);
  EXPECT_EQ(s.without_runs, 1u);
  const std::string md = slurp(dir / "leaderboard.md");
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 2 + 2 + 12) << md;  // title, blank, header, rule, rows
  EXPECT_NE(md.find("| " + format_percent(f.results[2]["mIoU"].get<double>()) + " |"), std::string::npos) << md;
  EXPECT_NE(md.find("b/c/report/index.html"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir / "leaderboard.csv"));
  EXPECT_NE(slurp(dir / "leaderboard.html").find("href=\"leaderboard.csv\""), std::string::npos);
  // A malformed runs.json: the error names it and the field; the old pages stay as they were.
  const std::string before = slurp(dir / "leaderboard.html");
  runs["runs"][1]["mIoU"] = "high";
  write_json(dir / "a" / "runs.json", runs);
  try {
    write_report_index(dir);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "a" / "runs.json").string() + ": runs[1]: mIoU: not a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(slurp(dir / "leaderboard.html"), before);
  EXPECT_THROW(write_report_index(f.dir.path / "configs"), InputError);  // no report there
}

TEST(Report, PageMatchesTheGoldenFile) {
  Fixture f;
  json m = json::parse(slurp(f.manifest));
  m["runs"][0]["reference"] = true;
  write_file_atomically(
      f.dir.path / "humanoidocc" / "metrics.csv",
      "step,mIoU,geometric_IoU,RayIoU,frames,seconds\n100,0.1,0.5,0.08,24,9.5\n200,0.2,0.6,nan,24,9.1\n");
  m["runs"][3]["val_log"] = "humanoidocc/metrics.csv";
  m["runs"][3]["settings"] = {{"lr", 0.0002}, {"backbone", "resnet18"}, {"frames", 4}};
  write_json(f.dir.path / "gate.json", {{"format", "hocc-gate/1"},
                                        {"pass", false},
                                        {"result", "r.json"},
                                        {"baseline", "b.json"},
                                        {"config", "gate.yaml"},
                                        {"checks",
                                         {{{"metric", "mIoU"},
                                           {"pass", true},
                                           {"baseline", 0.31},
                                           {"result", 0.32},
                                           {"delta_pp", 1.0},
                                           {"rule", "delta >= -2 pp"}},
                                          {{"metric", "RayIoU"},
                                           {"pass", false},
                                           {"baseline", 0.41},
                                           {"result", 0.35},
                                           {"delta_pp", -6.0},
                                           {"rule", "delta >= -2 pp"},
                                           {"reason", "6.00 pp below the baseline"}}}}});
  m["gate"] = "gate.json";
  m["gallery"]["animate"] = false;
  write_json(f.manifest, m);
  const fs::path out = f.dir.path / "report";
  write_report({f.manifest, out, false, 320, 180});
  const std::string text = report_text(out, f.dir.path);
  expect_matches_golden(text, "report.txt");
}

#ifdef HOCC_RENDER_HAS_DATA
// The dataset section and the dataset gallery (every view of a frame, the prediction of the gallery
// run, the clip's animation), pinned like the page above: a one-clip dataset with tiny images.
// A report of a tiny dataset with labels and a prediction (dataset section, class frequencies,
// dataset gallery), written to dir/report.
fs::path dataset_report(const fs::path& dir_path) {
  struct {
    fs::path path;
  } dir{dir_path};
  const fs::path root = test::tiny_cli_dataset(dir.path / "ds", "tiny", {40, 80, 120}, /*second_point=*/true);
  const GridSpec g = GridSpec::humanoid();
  const Dataset ds = Dataset::open(root);
  for (int f = 0; f < 2; ++f) {
    const std::string id = "00000" + std::to_string(f);
    OccupancyFrame o = OccupancyFrame::empty(g, 0);
    for (int i = 0; i < 200; ++i)
      for (int j = 0; j < 200; ++j) o.semantics[g.flat(i, j, 0)] = 10;
    for (int i = 90; i < 100 + 5 * f; ++i)
      for (int k = 1; k < 6; ++k) o.semantics[g.flat(i, 100, k)] = 9;
    o.mask_camera.assign(g.num_voxels(), 1);
    write_occupancy(ds.labels_path("c0", id), o);
    OccupancyFrame p = o;
    for (int k = 1; k < 6; ++k) p.semantics[g.flat(95, 101, k)] = 3;
    write_occupancy(dir.path / "pred" / "c0" / id / "labels.npz", p);
  }
  write_json(dir.path / "RESULT.json", make_result(5, true));
  const json m = {{"format", "hocc-report-manifest/1"},
                  {"title", "Dataset report"},
                  {"runs", {{{"name", "hocc"}, {"result", "RESULT.json"}, {"predictions", "pred"}}}},
                  {"dataset", {{"path", "ds"}, {"split", "val"}, {"max_frames", 2}}},
                  {"gallery", {{"run", "hocc"}, {"max_frames", 2}}},
                  {"provenance", {{"git_commit", "0123abcd"}}}};
  write_json(dir.path / "manifest.json", m);
  const fs::path out = dir.path / "report";
  write_report({dir.path / "manifest.json", out, false, 320, 180});
  return out;
}

TEST(Report, DatasetPageMatchesTheGoldenFile) {
  TempDir dir;
  const fs::path out = dataset_report(dir.path);
  const std::string text = report_text(out, dir.path);
  expect_matches_golden(text, "report_dataset.txt");
}
#endif

void expect_error_and_nothing_written(const fs::path& manifest, const fs::path& out, const std::string& needle) {
  try {
    write_report({manifest, out, false, 320, 180});
    ADD_FAILURE() << "no error for " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(out.filename().string() + "."), std::string::npos)
        << "left behind: " << e.path();
}

TEST(Report, MissingOrMalformedResultsGiveAClearErrorAndNoReport) {
  Fixture f;
  const fs::path out = f.dir.path / "bad_report";
  json m = json::parse(slurp(f.manifest));
  // A missing result file.
  json m1 = m;
  m1["runs"][1]["result"] = "nowhere/RESULT.json";
  write_json(f.dir.path / "m1.json", m1);
  expect_error_and_nothing_written(f.dir.path / "m1.json", out, "runs[1] (fbocc): result");
  // A malformed result file.
  write_file_atomically(f.dir.path / "broken.json", "{\"mIoU\": 0.3,");
  json m2 = m;
  m2["runs"][2]["result"] = "broken.json";
  write_json(f.dir.path / "m2.json", m2);
  expect_error_and_nothing_written(f.dir.path / "m2.json", out, "invalid JSON");
  // A number past double's range (found by tests/robustness/test_fuzz.cpp): nlohmann's out_of_range
  // escaped as an internal error.
  write_file_atomically(f.dir.path / "m2b.json", slurp(f.manifest).replace(1, 0, "\"x\": 1e999, "));
  expect_error_and_nothing_written(f.dir.path / "m2b.json", out, "m2b.json: invalid JSON");
  // A JSON that is not a result.
  write_json(f.dir.path / "notresult.json", {{"hello", 1}});
  json m3 = m;
  m3["runs"][0]["result"] = "notresult.json";
  write_json(f.dir.path / "m3.json", m3);
  expect_error_and_nothing_written(f.dir.path / "m3.json", out, "neither mIoU nor RayIoU");
  // Unknown manifest field, unknown ablation run, missing gallery file (after rendering started).
  json m4 = m;
  m4["runs"][0]["paramz"] = 3;
  write_json(f.dir.path / "m4.json", m4);
  expect_error_and_nothing_written(f.dir.path / "m4.json", out, "unknown field 'paramz'");
  json m5 = m;
  m5["ablations"][0]["runs"][0] = "ghost";
  write_json(f.dir.path / "m5.json", m5);
  expect_error_and_nothing_written(f.dir.path / "m5.json", out, "'ghost' is not the name of a run");
  json m6 = m;
  m6["gallery"]["frames"][0]["gt"] = "gallery/none.npz";
  write_json(f.dir.path / "m6.json", m6);
  expect_error_and_nothing_written(f.dir.path / "m6.json", out, "none.npz");
  expect_error_and_nothing_written(f.dir.path / "absent.json", out, "absent.json: file missing");
  // A fidelity file that `hocc annotate --fidelity` did not write.
  write_json(f.dir.path / "fid.json", {{"box_iou", 0.87}});
  json m7 = m;
  m7["fidelity"] = "fid.json";
  write_json(f.dir.path / "m7.json", m7);
  expect_error_and_nothing_written(f.dir.path / "m7.json", out, "fid.json: all: missing");
  // A rig-coverage folder without its JSON, and one whose JSON lacks a field.
  json m8 = m;
  m8["rig_coverage"] = "nowhere";
  write_json(f.dir.path / "m8.json", m8);
  expect_error_and_nothing_written(f.dir.path / "m8.json", out, "rig_coverage " + (f.dir.path / "nowhere").string());
  json cov = json::parse(slurp(f.dir.path / "cov" / "coverage.json"));
  cov["rigs"][0]["poses"][0].erase("lidar_floor_min_m");
  write_json(f.dir.path / "cov2" / "coverage.json", cov);
  json m9 = m;
  m9["rig_coverage"] = "cov2";
  write_json(f.dir.path / "m9.json", m9);
  expect_error_and_nothing_written(f.dir.path / "m9.json", out,
                                   "coverage.json: rigs[0].poses[0]: lidar_floor_min_m: missing");
}

// ---- headless Chromium ----

const char* kChromium = "/usr/bin/chromium";

// Injected at the top of <head> of a copy of index.html: records console errors, failed loads and
// uncaught errors; once the charts have drawn (or after a timeout) writes a JSON verdict into the DOM.
const char* kCheckScript = R"JS(<script>
(function () {
  var errors = [];
  var origError = console.error;
  console.error = function () { errors.push(Array.prototype.join.call(arguments, ' ')); origError.apply(console, arguments); };
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) errors.push('failed to load ' + (t.src || t.href));
    else errors.push('error: ' + (e.message || e));
  }, true);
  window.addEventListener('unhandledrejection', function (e) { errors.push('unhandled rejection: ' + e.reason); });
  function verdict() {
    var charts = Array.prototype.map.call(document.querySelectorAll('div.chart'), function (d) {
      var c = d.querySelector('canvas'), ink = 0;
      if (c) {
        var g = c.getContext('2d'), px = g.getImageData(0, 0, c.width, c.height).data;
        for (var i = 0; i < px.length; i += 4) if (px[i + 3] > 0 && (px[i] < 235 || px[i + 1] < 235 || px[i + 2] < 235)) ink++;
      }
      return {id: d.id, drawn: d.getAttribute('data-drawn') === '1', ink: ink, marks: +(d.getAttribute('data-marks') || 0)};
    });
    var images = Array.prototype.map.call(document.images, function (im) {
      return {src: im.getAttribute('src'), ok: im.complete && im.naturalWidth > 0, w: im.naturalWidth};
    });
    // Each 3D viewer, through each of its layers: what it drew and the ink on its canvas.
    var viewers = Array.prototype.map.call(document.querySelectorAll('div.viewer'), function (el) {
      var sel = el.querySelector('select'), layers = [];
      if (sel) for (var i = 0; i < sel.options.length; ++i) {
        sel.value = String(i);
        sel.dispatchEvent(new Event('change'));
        var c = el.querySelector('canvas'), t = document.createElement('canvas'), ink = 0;
        t.width = c.width; t.height = c.height;
        var g = t.getContext('2d');
        g.drawImage(c, 0, 0);
        var px = g.getImageData(0, 0, t.width, t.height).data;
        var sum = 0;
        for (var q = 0; q < px.length; q += 4) {
          if (px[q] < 235 || px[q + 1] < 235 || px[q + 2] < 235) ink++;
          sum = (sum * 31 + px[q] + 7 * px[q + 1] + 13 * px[q + 2]) % 1000000007;
        }
        layers.push({name: el.getAttribute('data-layer'), voxels: +el.getAttribute('data-voxels'),
                     instances: +el.getAttribute('data-instances'), ink: ink, checksum: sum,
                     legend: el.querySelectorAll('.viewer-legend input').length});
      }
      return {id: el.id, drawn: el.getAttribute('data-drawn') === '1', layers: layers};
    });
    var pre = document.createElement('pre');
    pre.id = 'hocc-check';
    pre.textContent = JSON.stringify({errors: errors, charts: charts, images: images, viewers: viewers});
    document.body.appendChild(pre);
  }
  var tries = 0;
  function poll() {
    var all = document.querySelectorAll('div.chart'), done = 0;
    all.forEach(function (d) { if (d.getAttribute('data-drawn') === '1' || d.textContent.indexOf('chart failed') >= 0) done++; });
    var imgs = Array.prototype.every.call(document.images, function (im) { return im.complete; });
    var views = Array.prototype.every.call(document.querySelectorAll('div.viewer'), function (el) {
      return el.getAttribute('data-drawn') === '1' || el.textContent.indexOf('3D view failed') >= 0;
    });
    if ((done === all.length && imgs && views) || ++tries > 400) verdict(); else setTimeout(poll, 50);
  }
  window.addEventListener('load', function () {
    document.querySelectorAll('div.viewer button').forEach(function (b) { b.click(); });  // a reader opening each
    setTimeout(poll, 50);
  });
})();
</script>)JS";

std::string run_capture(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

// Opens a copy of out/<page> with `script` (kCheckScript by default) in headless Chromium and
// returns its verdict, the JSON it writes into <pre id="hocc-check">.
json browser_verdict(const fs::path& out, const fs::path& profile, std::string* dom_out = nullptr,
                     const std::string& page = "index.html", const char* script = kCheckScript) {
  std::string html = slurp(out / page);
  const size_t head = html.find("<head>");
  if (head == std::string::npos) throw std::runtime_error("no <head>");
  html.insert(head + 6, script);
  write_file_atomically(out / "index_check.html", html);
  fs::create_directories(profile);
  const std::string cmd = std::string(kChromium) +
                          " --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader"
                          " --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --virtual-time-budget=30000 --user-data-dir='" +
                          profile.string() + "' --dump-dom 'file://" + (out / "index_check.html").string() +
                          "' 2>/dev/null";
  const std::string dom = run_capture(cmd);
  if (dom_out) *dom_out = dom;
  const size_t a = dom.find("<pre id=\"hocc-check\">");
  if (a == std::string::npos) throw std::runtime_error("no verdict in the DOM; got " + dom.substr(0, 500));
  const size_t b = dom.find("</pre>", a);
  std::string text = dom.substr(a + 21, b - a - 21);
  for (const auto& [esc, ch] : std::vector<std::pair<std::string, std::string>>{
           {"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (size_t p = 0; (p = text.find(esc, p)) != std::string::npos; p += ch.size()) text.replace(p, esc.size(), ch);
  }
  return json::parse(text);
}

TEST(ReportBrowser, OpensInHeadlessChromiumWithChartsImagesAndNoErrors) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed";
  Fixture f;
  const fs::path out = f.dir.path / "report";
  write_report({f.manifest, out, false, 480, 270});
  std::string dom;
  const json v = browser_verdict(out, f.dir.path / "chromium-profile", &dom);
  EXPECT_TRUE(v["errors"].empty()) << v["errors"].dump(2);
  ASSERT_GE(v["charts"].size(), 5u);
  for (const auto& c : v["charts"]) {
    EXPECT_TRUE(c["drawn"].get<bool>()) << c.dump();
    EXPECT_GT(c["ink"].get<int>(), 500) << c.dump();
    EXPECT_GT(c["marks"].get<int>(), 0) << "a chart that draws none of its data: " << c.dump();
  }
  ASSERT_GE(v["images"].size(), 2u);
  for (const auto& im : v["images"]) EXPECT_TRUE(im["ok"].get<bool>()) << im.dump();
  // The gallery pair's 3D viewer: every layer draws, with the voxel counts of the files (a floor of
  // 200 x 200 and a 30 x 30 x 7 block; the prediction's block 4 voxels longer, those of another
  // class where the ground truth is free: 840 false positives).
  ASSERT_EQ(v["viewers"].size(), 1u) << v.dump(2);
  const json& vw = v["viewers"][0];
  EXPECT_TRUE(vw["drawn"].get<bool>()) << vw.dump();
  ASSERT_EQ(vw["layers"].size(), 4u) << vw.dump();
  const std::vector<std::pair<std::string, int>> want = {{"ground truth", 46300},
                                                         {"prediction", 200 * 200 + 34 * 30 * 7},
                                                         {"errors, observed voxels", 200 * 200 + 34 * 30 * 7},
                                                         {"errors, inside the camera mask", 200 * 200 + 34 * 30 * 7}};
  for (size_t i = 0; i < want.size(); ++i) {
    const json& l = vw["layers"][i];
    EXPECT_EQ(l["name"], want[i].first) << l.dump();
    EXPECT_EQ(l["voxels"].get<int>(), want[i].second) << l.dump();
    EXPECT_GT(l["instances"].get<int>(), 0) << l.dump();
    EXPECT_LT(l["instances"].get<int>(), l["voxels"].get<int>()) << "hidden voxels are not drawn: " << l.dump();
    EXPECT_GT(l["ink"].get<int>(), 5000) << "the canvas draws: " << l.dump();
  }
  EXPECT_EQ(vw["layers"][0]["legend"].get<int>(), 2);  // floor's and the block's classes
  // Each layer draws its own picture (the error view in the error palette).
  EXPECT_NE(vw["layers"][0]["checksum"], vw["layers"][1]["checksum"]);
  EXPECT_NE(vw["layers"][0]["checksum"], vw["layers"][2]["checksum"]);
  // The tables in the rendered DOM hold the numbers of the results.
  for (size_t i = 0; i < 4; ++i)
    EXPECT_NE(dom.find(">" + format_percent(f.results[i]["mIoU"].get<double>()) + "</td>"), std::string::npos);
}

// The dataset section's charts (class frequencies among them) draw their data too.
TEST(ReportBrowser, DatasetPageChartsDrawTheirData) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed";
  TempDir dir;
  const json v = browser_verdict(dataset_report(dir.path), dir.path / "chromium-profile");
  EXPECT_TRUE(v["errors"].empty()) << v["errors"].dump(2);
  ASSERT_GE(v["charts"].size(), 1u);
  bool classes = false;
  for (const auto& c : v["charts"]) {
    classes |= c["id"] == "chart-class_freq";
    EXPECT_TRUE(c["drawn"].get<bool>()) << c.dump();
    EXPECT_GT(c["marks"].get<int>(), 0) << "a chart that draws none of its data: " << c.dump();
  }
  EXPECT_TRUE(classes) << v["charts"].dump();
}

// The leaderboard as a reader uses it: a click on mIoU puts the best run first, the data-profile
// menu keeps only that profile's rows, and every row links to its report.
const char* kLeaderboardScript = R"JS(<script>
window.addEventListener('load', function () {
  var t = document.getElementById('table-leaderboard'), head = t.tHead.rows[0].cells, mi = -1, out = {};
  for (var i = 0; i < head.length; ++i) if (head[i].textContent === 'mIoU') mi = i;
  head[mi].click();
  var v = Array.prototype.map.call(t.tBodies[0].rows, function (r) { return parseFloat(r.cells[mi].textContent); });
  out.sorted = t.getAttribute('data-sorted');
  out.first = v[0];
  out.max = Math.max.apply(null, v);
  var menu = document.getElementById('profile');
  menu.value = 'home_quick';
  menu.dispatchEvent(new Event('change'));
  out.shown = +t.getAttribute('data-shown');
  out.links = Array.prototype.map.call(t.querySelectorAll('tbody a'), function (a) { return a.getAttribute('href'); });
  var pre = document.createElement('pre');
  pre.id = 'hocc-check';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>)JS";

TEST(ReportBrowser, LeaderboardSortsFiltersAndLinks) {
  if (!fs::exists(kChromium)) GTEST_SKIP() << "chromium is not installed";
  Fixture f;
  const fs::path dir = f.dir.path / "all";
  write_report({f.manifest, dir / "a", false, 160, 90});
  write_report({f.manifest, dir / "b", false, 160, 90});
  json runs = json::parse(slurp(dir / "b" / "runs.json"));
  runs["data"] = "home_quick";
  write_json(dir / "b" / "runs.json", runs);
  write_report_index(dir);
  const json v = browser_verdict(dir, f.dir.path / "chromium-profile", nullptr, "leaderboard.html", kLeaderboardScript);
  EXPECT_EQ(v["sorted"], "mIoU descending") << v.dump();
  EXPECT_DOUBLE_EQ(v["first"].get<double>(), v["max"].get<double>()) << v.dump();
  EXPECT_EQ(v["shown"].get<int>(), 6) << v.dump();  // the runs of report b
  ASSERT_EQ(v["links"].size(), 12u) << v.dump();
  for (const auto& l : v["links"]) EXPECT_TRUE(fs::exists(dir / l.get<std::string>())) << l;
}

}  // namespace
}  // namespace hocc::render
