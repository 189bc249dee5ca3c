// The bad-input catalogue (docs/ROBUSTNESS.md): each case runs the built `hocc` as a user would on
// one bad input and asserts the promise of the project: exit status 2, exactly one line on stderr
// ("hocc: error: ...") naming the file or option and the field, no output left where the user
// pointed, no temporary left anywhere in the case's folder, and nothing of the user's deleted.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/cli_util.h"
#include "core/atomic_file.h"
#include "core/dir_lock.h"
#include "core/occupancy.h"
#include "data/dataset.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

const fs::path kConfigs = fs::path(hocc::test::source_dir()) / "configs";

struct Case {
  std::string name;
  /// Prepares the input under `dir` (empty, created) and returns the hocc arguments.
  std::function<std::string(const fs::path& dir)> setup;
  std::vector<std::string> expect;   ///< substrings of the one stderr line ("DIR" = the case's folder)
  std::vector<std::string> absent;   ///< paths under dir that must not exist afterwards
  std::vector<std::string> present;  ///< paths under dir that must still exist (the user's files)
};

using test::put;

void edit(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = read_file(p);
  const size_t at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error(p.string() + ": no '" + from + "'");
  s.replace(at, from.size(), to);
  put(p, s);
}

fs::path dataset(const fs::path& dir) { return test::tiny_cli_dataset(dir / "ds"); }

// A labels file of the humanoid grid, all free, every voxel observed.
void labels(const fs::path& p) {
  OccupancyFrame o = OccupancyFrame::empty(GridSpec::humanoid(), 0);
  o.mask_camera.assign(o.size(), 1);
  o.mask_lidar.assign(o.size(), 1);
  fs::create_directories(p.parent_path());
  write_occupancy(p, o);
}

void add(std::vector<Case>& c, std::string name, std::function<std::string(const fs::path&)> setup,
         std::vector<std::string> expect, std::vector<std::string> absent = {}, std::vector<std::string> present = {}) {
  c.push_back({std::move(name), std::move(setup), std::move(expect), std::move(absent), std::move(present)});
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("no '" + from + "'");
  return s.replace(at, from.size(), to);
}

std::string pcd_header(const std::string& points) {
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + points +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA binary\n";
}

std::vector<Case> catalogue() {
  const std::string model = q(kConfigs / "models" / "humanoidocc_small.yaml");
  std::vector<Case> c;
  auto info = [](std::function<void(const fs::path& ds)> spoil) {
    return [spoil](const fs::path& d) {
      const fs::path ds = dataset(d);
      spoil(ds);
      return "info " + q(ds);
    };
  };
  // --- hocc info: every reader of the dataset format
  add(c, "info/missing folder", [](const fs::path& d) { return "info " + q(d / "nope"); },
      {"DIR/nope: dataset folder not found"});
  add(c, "info/unknown key",
      info([](const fs::path& ds) { edit(ds / "dataset.yaml", "scene_type:", "scene_typo: x\nscene_type:"); }),
      {"DIR/ds/dataset.yaml: scene_typo: unknown key"});
  add(c, "info/duplicate key",
      info([](const fs::path& ds) { edit(ds / "dataset.yaml", "scene_type:", "name: again\nscene_type:"); }),
      {"DIR/ds/dataset.yaml", "name"});
  add(c, "info/format", info([](const fs::path& ds) { edit(ds / "dataset.yaml", "hocc-dataset", "other"); }),
      {"DIR/ds/dataset.yaml: format"});
  add(c, "info/version", info([](const fs::path& ds) { edit(ds / "dataset.yaml", "version: 1", "version: 2"); }),
      {"DIR/ds/dataset.yaml: version"});
  add(c, "info/clip name leaves the dataset",
      info([](const fs::path& ds) { edit(ds / "dataset.yaml", "clips: [c0]", "clips: [../c0]"); }),
      {"DIR/ds/dataset.yaml: clips: clip name '../c0'"});
  add(c, "info/frame id leaves the clip",
      info([](const fs::path& ds) { edit(ds / "c0" / "clip.json", "\"000001\"", "\"../../../x\""); }),
      {"DIR/ds/c0/clip.json: frames[1]: 'id' '../../../x'"});
  add(c, "info/absolute frame id",
      info([](const fs::path& ds) { edit(ds / "c0" / "clip.json", "\"000001\"", "\"/tmp/x\""); }),
      {"DIR/ds/c0/clip.json: frames[1]: 'id' '/tmp/x'"});
  add(c, "info/clip.json not JSON", info([](const fs::path& ds) { put(ds / "c0" / "clip.json", "{frames"); }),
      {"DIR/ds/c0/clip.json"});
  add(c, "info/pose with null", info([](const fs::path& ds) {
        const fs::path p = ds / "c0" / "clip.json";
        auto j = nlohmann::json::parse(read_file(p));
        j["frames"][1]["T_world_from_ego"][3] = nullptr;
        put(p, j.dump());
      }),
      {"DIR/ds/c0/clip.json: frame 000001", "T_world_from_ego"});
  add(c, "info/pose of 1e999", info([](const fs::path& ds) {
        const fs::path p = ds / "c0" / "clip.json";
        std::string s = read_file(p);
        const size_t at = s.find("T_world_from_ego\":[") + std::strlen("T_world_from_ego\":[");
        s.replace(at, s.find(',', at) - at, "1e999");
        put(p, s);
      }),
      {"DIR/ds/c0/clip.json"});
  add(c, "info/timestamps go back", info([](const fs::path& ds) {
        const fs::path p = ds / "c0" / "clip.json";
        auto j = nlohmann::json::parse(read_file(p));
        j["frames"][1]["timestamp_s"] = -1.0;
        put(p, j.dump());
      }),
      {"DIR/ds/c0/clip.json: frame 000001", "timestamp_s"});
  add(c, "info/empty lidar.pcd", info([](const fs::path& ds) { put(ds / "c0" / "000000" / "lidar.pcd", ""); }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD file is empty"});
  add(c, "info/POINTS -5", info([](const fs::path& ds) { put(ds / "c0" / "000000" / "lidar.pcd", pcd_header("-5")); }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD WIDTH"});
  add(c, "info/POINTS beyond the body", info([](const fs::path& ds) {
        put(ds / "c0" / "000000" / "lidar.pcd", pcd_header("1000") + std::string(24, '\0'));
      }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD body has 24 bytes for POINTS 1000"});
  add(c, "info/compressed size past the end", info([](const fs::path& ds) {
        const fs::path p = ds / "c0" / "000000" / "lidar.pcd";
        std::string s = read_file(p);
        const size_t body = s.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
        const uint32_t big = 1u << 31;
        std::memcpy(s.data() + body, &big, 4);
        put(p, s);
      }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD compressed size 2147483648 runs past the end"});
  add(c, "info/PCD of 4 GB claimed", info([](const fs::path& ds) {
        put(ds / "c0" / "000000" / "lidar.pcd",
            pcd_header("357913941").replace(pcd_header("357913941").find("binary"), 6, "binary_compressed") +
                std::string(8, '\x7f') + "xx");
      }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD compressed size"});
  add(c, "info/NaN point", info([](const fs::path& ds) {
        const float nan = std::nanf("");
        std::string body(12, '\0');
        std::memcpy(body.data(), &nan, 4);
        put(ds / "c0" / "000000" / "lidar.pcd", pcd_header("1") + body);
      }),
      {"DIR/ds/c0/000000/lidar.pcd: point 0 has a NaN"});
  // libFuzzer's input (tests/fuzz/): header lines in the body made PCL's reader crash (SIGSEGV).
  add(c, "info/PCD header lines after DATA", info([](const fs::path& ds) {
        put(ds / "c0" / "000000" / "lidar.pcd",
            pcd_header("4") + "# .PCD t\nVERSION 0.7\nFIELDS ce\nSZ" + std::string(27, '?'));
      }),
      {"DIR/ds/c0/000000/lidar.pcd: PCD body begins with a line that PCL's reader takes for header"});
  add(c, "info/truncated image", info([](const fs::path& ds) {
        const fs::path p = ds / "c0" / "000001" / "front.png";
        put(p, read_file(p).substr(0, 40));
      }),
      {"DIR/ds/c0/000001/front.png"});
  add(c, "info/boxes.json size 0", info([](const fs::path& ds) {
        put(ds / "c0" / "000000" / "boxes.json",
            "{\"boxes\": [{\"id\": 3, \"class_id\": 1, \"center_m\": [1, 0, 0], \"size_m\": [0, 1, 1], "
            "\"yaw_rad\": 0}]}");
      }),
      {"DIR/ds/c0/000000/boxes.json", "size_m"});
  add(c, "info/negative image width", info([](const fs::path& ds) { edit(ds / "rig.yaml", "width: ", "width: -"); }),
      {"DIR/ds/rig.yaml: cameras[0]"});
  add(c, "info/camera name with a slash",
      info([](const fs::path& ds) { edit(ds / "rig.yaml", "name: front", "name: ../front"); }),
      {"DIR/ds/rig.yaml", "camera name '../front'"});
  add(c, "info/labels of an interrupted annotate", info([](const fs::path& ds) {
        labels(ds / "c0" / "000000" / "labels.npz");
        put(ds / Dataset::kAnnotatingMarker, "hocc annotate, pid 1\n");
      }),
      {"DIR/ds/.annotating: the labels are incomplete"});
  add(c, "info/corrupt labels.npz",
      info([](const fs::path& ds) { put(ds / "c0" / "000000" / "labels.npz", "PK\x03\x04garbage"); }),
      {"DIR/ds/c0/000000/labels.npz"});

  // --- hocc simulate
  add(c, "simulate/missing config",
      [](const fs::path& d) { return "simulate --config " + q(d / "no.yaml") + " --out " + q(d / "out"); },
      {"DIR/no.yaml"}, {"out"});
  add(c, "simulate/unknown key",
      [](const fs::path& d) {
        put(d / "data.yaml", "base: " + (kConfigs / "data" / "home_smoke.yaml").string() + "\ncolour: red\n");
        return "simulate --config " + q(d / "data.yaml") + " --out " + q(d / "out");
      },
      {"DIR/data.yaml", "colour: unknown key"}, {"out"});
  add(c, "simulate/a key that is a list",  // found by Fuzz.DataConfig: it was yaml-cpp's "bad conversion", exit 1
      [](const fs::path& d) {
        put(d / "data.yaml", "base: " + (kConfigs / "data" / "home_smoke.yaml").string() + "\nscene:\n  [a]: 1\n");
        return "simulate --config " + q(d / "data.yaml") + " --out " + q(d / "out");
      },
      {"DIR/data.yaml: scene: a key that is a list"}, {"out"});
  add(c, "simulate/--out is the user's folder",
      [](const fs::path& d) {
        put(d / "mine" / "thesis.tex", "precious");
        return "simulate --config " + q(kConfigs / "data" / "home_smoke.yaml") + " --out " + q(d / "mine");
      },
      {"DIR/mine: output folder exists and is not empty"}, {}, {"mine/thesis.tex"});
  add(c, "simulate/--out is a file",
      [](const fs::path& d) {
        put(d / "file", "x");
        return "simulate --config " + q(kConfigs / "data" / "home_smoke.yaml") + " --out " + q(d / "file");
      },
      {"DIR/file: output folder exists"}, {}, {"file"});

  // --- hocc annotate: options are checked before any label is touched
  auto annotate = [](const std::string& opts) {
    return [opts](const fs::path& d) { return "annotate --data " + q(dataset(d)) + " " + opts; };
  };
  add(c, "annotate/--fidelity-stride 0", annotate("--fidelity-stride 0"), {"--fidelity-stride"}, {"ds/.annotating"});
  add(c, "annotate/--threads 5000", annotate("--threads 5000"), {"--threads", "1024"}, {"ds/.annotating"});
  add(c, "annotate/--camera-stride 0", annotate("--camera-stride 0"), {"camera stride"}, {"ds/.annotating"});
  add(c, "annotate/--cell-fraction 0", annotate("--cell-fraction 0"), {"cell_fraction"}, {"ds/.annotating"});
  add(c, "annotate/--box-margin -1", annotate("--box-margin -1"), {"box margin"}, {"ds/.annotating"});
  add(c, "annotate/--poses", annotate("--poses imu"), {"imu"}, {"ds/.annotating"});
  add(c, "annotate/--align", annotate("--align magic"), {"magic"}, {"ds/.annotating"});
  add(c, "annotate/--align-scales fine to coarse", annotate("--poses odometry --align icp --align-scales 0.1,0.2"),
      {"align scales", "decreasing", "0.1,0.2"}, {"ds/.annotating"});
  add(c, "annotate/--align-scales without icp", annotate("--align-scales 0.2"), {"--align-scales", "--align icp"},
      {"ds/.annotating"});
  add(c, "annotate/--clips", annotate("--clips nope"), {"no clip named 'nope'"}, {"ds/.annotating"});

  // --- hocc eval and merge
  auto eval = [](const std::string& opts, std::function<void(const fs::path& d)> prep = {}) {
    return [opts, prep](const fs::path& d) {
      const fs::path gt = dataset(d);
      for (const char* f : {"000000", "000001"}) {
        labels(gt / "c0" / f / "labels.npz");
        labels(d / "pred" / "c0" / f / "labels.npz");
      }
      if (prep) prep(d);
      return "eval --gt " + q(gt) + " --pred " + q(d / "pred") + " --out " + q(d / "r.json") + " " + opts;
    };
  };
  // The humanoid preset with one piece of text replaced, as --metric-config.
  auto metric_config = [eval](const std::string& from, const std::string& to) {
    return eval("--metric-config MC", [from, to](const fs::path& d) {
      std::string s = read_file(kConfigs / "metrics" / "humanoid.yaml");
      put(d / "mc.yaml", s.replace(s.find(from), from.size(), to));
    });
  };
  add(c, "eval/--shard 0/-2", eval("--preset humanoid --shard 0/-2"), {"--shard"}, {"r.json"});
  add(c, "eval/--shard 2/2", eval("--preset humanoid --shard 2/2"), {"--shard"}, {"r.json"});
  add(c, "eval/--threads 99999", eval("--preset humanoid --threads 99999"), {"--threads"}, {"r.json"});
  add(c, "eval/--out names a folder",
      eval("--preset humanoid", [](const fs::path& d) { fs::create_directories(d / "r.json"); }),
      {"DIR/r.json: is a folder"}, {}, {"r.json"});
  add(c, "eval/grid of a million voxels per axis", metric_config("voxel_m: 0.1}", "voxel_m: 0.00001}"),
      {"DIR/mc.yaml: grid", "voxels along axis x (at most 4096"}, {"r.json"});
  add(c, "eval/unknown preset", eval("--preset nope"), {"nope"}, {"r.json"});
  add(c, "eval/corrupt prediction",
      eval("--preset humanoid", [](const fs::path& d) { put(d / "pred" / "c0" / "000000" / "labels.npz", "PK"); }),
      {"DIR/pred/c0/000000/labels.npz"}, {"r.json"});
  add(c, "eval/metric config lists an id twice",
      metric_config("classes: home", "classes: {names: [free, a, b], free_id: 0, evaluated: [1, 2, 1]}"),
      {"DIR/mc.yaml: classes: evaluated id 1 is listed twice"}, {"r.json"});
  add(c, "eval/two ray variants of one name", metric_config("{name: RayIoU-fine,", "{name: RayIoU,"),
      {"DIR/mc.yaml: rays.variants[1].name: ray variant 'RayIoU' is given twice"}, {"r.json"});
  add(c, "eval/azimuth step 0",
      metric_config("pattern: sparseocc", "pattern: {elevations_deg: [0, 10], azimuth_step_deg: 0}"),
      {"DIR/mc.yaml: rays.pattern", "azimuth_step_deg must be in [0.1, 360]"}, {"r.json"});
  add(c, "merge/not JSON",
      [](const fs::path& d) {
        put(d / "a.json", "{");
        return "merge " + q(d / "a.json") + " --out " + q(d / "m.json");
      },
      {"DIR/a.json"}, {"m.json"});
  add(c, "merge/missing shard",
      [](const fs::path& d) { return "merge " + q(d / "s0.json") + " --out " + q(d / "m.json"); }, {"DIR/s0.json"},
      {"m.json"});

  // --- hocc gate and compare
  add(c, "gate/missing baseline",
      [](const fs::path& d) {
        return "gate --result " + q(d / "r.json") + " --baseline " + q(d / "b.json") + " --config " +
               q(kConfigs / "gates" / "quick.yaml");
      },
      {"DIR/b.json: baseline not found"});
  add(c, "compare/--resamples -1",
      [](const fs::path& d) { return "compare " + q(d / "a.json") + " " + q(d / "b.json") + " --resamples -1"; },
      {"--resamples"});
  add(c, "compare/missing side",
      [](const fs::path& d) {
        return "compare " + q(d / "a.json") + " " + q(d / "b.json") + " --out " + q(d / "c.json");
      },
      {"DIR/a.json"}, {"c.json"});

  // --- hocc report
  auto manifest = [](const std::string& extra) {
    return [extra](const fs::path& d) {
      put(d / "r.json", "{\"mIoU\": 0.5, \"RayIoU\": 0.4}");
      put(d / "m.json",
          "{\"format\": \"hocc-report-manifest/1\", \"runs\": [{\"name\": \"a\", \"result\": \"r.json\"}]" + extra +
              "}");
      return "report --results " + q(d / "m.json") + " --out " + q(d / "rep");
    };
  };
  add(c, "report/ablation name leaves the report",
      manifest(", \"ablations\": [{\"name\": \"../x\", \"variable\": \"v\", \"runs\": [\"a\"]}]"),
      {"DIR/m.json: ablations[0]: name '../x'"}, {"rep", "x.md"});
  add(c, "report/ablation name with HTML",
      manifest(", \"ablations\": [{\"name\": \"q\\\"><img src=x>\", \"variable\": \"v\", \"runs\": [\"a\"]}]"),
      {"DIR/m.json: ablations[0]: name"}, {"rep"});
  add(c, "report/unknown field", manifest(", \"colour\": 1"), {"DIR/m.json", "colour"}, {"rep"});
  add(c, "report/missing manifest",
      [](const fs::path& d) { return "report --results " + q(d / "m.json") + " --out " + q(d / "rep"); },
      {"DIR/m.json"}, {"rep"});
  add(c, "report/--index without reports",
      [](const fs::path& d) {
        put(d / "old" / "index.html", "<html></html>");
        return "report --index " + q(d);
      },
      {"DIR: no report with runs.json found"}, {"leaderboard.html", "leaderboard.md"});
  add(c, "report/--index malformed runs.json",
      [](const fs::path& d) {
        put(d / "r" / "index.html", "<html></html>");
        put(d / "r" / "runs.json", "{\"format\": \"hocc-report-runs/1\", \"runs\": [{\"name\": 3}]}");
        return "report --index " + q(d);
      },
      {"DIR/r/runs.json: runs[0]: name"}, {"leaderboard.html"});
  add(c, "report/--index with --results",
      [](const fs::path& d) { return "report --index " + q(d) + " --results " + q(d / "m.json"); }, {"--index"},
      {"leaderboard.html"});

  // --- hocc train, predict, model-info
  add(c, "train/missing config",
      [](const fs::path& d) {
        return "train --config " + q(d / "no.yaml") + " --data " + q(dataset(d)) + " --out " + q(d / "run");
      },
      {"DIR/no.yaml"}, {"run"});
  add(c, "train/unknown key",
      [](const fs::path& d) {
        put(d / "m.yaml", read_file(kConfigs / "models" / "humanoidocc_small.yaml") + "colour: red\n");
        return "train --config " + q(d / "m.yaml") + " --data " + q(dataset(d)) + " --out " + q(d / "run");
      },
      {"DIR/m.yaml", "colour"}, {"run"});
  add(c, "train/no labels",
      [model](const fs::path& d) {
        return "train --config " + model + " --data " + q(dataset(d)) + " --split val --out " + q(d / "run");
      },
      {"labels.npz"}, {"run"});
  add(c, "train/--max-steps 0",
      [model](const fs::path& d) {
        return "train --config " + model + " --data " + q(d) + " --out " + q(d / "run") + " --max-steps 0";
      },
      {"--max-steps"}, {"run"});
  add(c, "train/--resume from a truncated checkpoint",
      [model](const fs::path& d) {
        const fs::path ds = dataset(d);
        for (const char* f : {"000000", "000001"}) labels(ds / "c0" / f / "labels.npz");
        put(d / "run" / "checkpoint.pt", "PK\x03\x04 not a checkpoint");
        return "train --config " + model + " --data " + q(ds) + " --split val --out " + q(d / "run") + " --resume";
      },
      {"DIR/run/checkpoint.pt: cannot resume from it"}, {"run/model.pt"}, {"run/checkpoint.pt"});
  add(c, "predict/not a run",
      [](const fs::path& d) {
        fs::create_directories(d / "run");
        return "predict --run " + q(d / "run") + " --data " + q(dataset(d)) + " --out " + q(d / "pred");
      },
      {"DIR/run", "config.yaml"}, {"pred"});
  add(c, "model-info/unknown model",
      [](const fs::path& d) {
        put(d / "m.yaml", "model: nonet\n");
        return "model-info --config " + q(d / "m.yaml");
      },
      {"DIR/m.yaml", "nonet"});
  add(c, "model-info/--points 0", [model](const fs::path&) { return "model-info --config " + model + " --points 0"; },
      {"--points"});

  // --- hocc render
  add(c, "render/missing labels",
      [](const fs::path& d) { return "render --labels " + q(d / "a.npz") + " --out " + q(d / "img"); }, {"DIR/a.npz"},
      {"img"});
  add(c, "render/corrupt labels",
      [](const fs::path& d) {
        put(d / "a.npz", std::string(300, 'z'));
        return "render --labels " + q(d / "a.npz") + " --out " + q(d / "img");
      },
      {"DIR/a.npz"}, {"img"});
  add(c, "render/neither input", [](const fs::path& d) { return "render --out " + q(d / "img"); },
      {"give either --labels or --dataset"}, {"img"});
  add(c, "render/--width 5",
      [](const fs::path& d) { return "render --labels " + q(d / "a.npz") + " --width 5 --out " + q(d / "img"); },
      {"--width"}, {"img"});
  add(c, "render/--force over the user's folder",
      [](const fs::path& d) {
        labels(d / "a.npz");
        put(d / "mine" / "thesis.tex", "precious");
        return "render --labels " + q(d / "a.npz") + " --no-lidar --out " + q(d / "mine") + " --force";
      },
      {"DIR/mine: exists and is not a hocc render folder"}, {}, {"mine/thesis.tex"});

  // --- hocc run
  auto experiment = [](const std::string& text) {
    return [text](const fs::path& d) {
      put(d / "exp.yaml", "name: x\nout_dir: " + (d / "out").string() + "\nstages:\n  simulate: {config: " +
                              (kConfigs / "data" / "home_smoke.yaml").string() + "}\n" + text);
      return "run --config " + q(d / "exp.yaml");
    };
  };
  add(c, "run/missing config", [](const fs::path& d) { return "run --config " + q(d / "exp.yaml"); }, {"DIR/exp.yaml"});
  add(c, "run/unknown stage", experiment("  simulat: {}\n"), {"DIR/exp.yaml: stages.simulat: unknown stage"}, {"out"});
  add(c, "run/model name leaves the out dir",
      experiment("  annotate: {}\n  models:\n    - {name: ../up, config: " +
                 (kConfigs / "models" / "humanoidocc_small.yaml").string() + "}\n"),
      {"DIR/exp.yaml: stages.models[0].name"}, {"out", "up"});
  add(c, "run/ablation name leaves the report",
      experiment("  annotate: {}\n  train: {config: " + (kConfigs / "models" / "humanoidocc_small.yaml").string() +
                 "}\nablations:\n  - {name: ../../x, variable: v, runs: [humanoidocc_small]}\n"),
      {"DIR/exp.yaml: ablations[0].name"}, {"out"});
  add(c, "run/slurm resources", experiment("slurm:\n  train: {mem: '8 G'}\n"),
      {"DIR/exp.yaml: slurm.train.mem: '8 G' is not a Slurm value"}, {"out"});
  add(c, "run/slurm options without slurm",
      [experiment](const fs::path& d) { return experiment("")(d) + " --partition gpu"; },
      {"--partition and --slurm-opt need --executor slurm"}, {"out"});
  add(c, "run/bad slurm option",
      [experiment](const fs::path& d) { return experiment("")(d) + " --executor slurm --slurm-opt 'Time=1'"; },
      {"--slurm-opt Time=1: expected key=value"}, {"out"});

  // --- the command line itself
  // --- hocc rig-coverage: rigs, bodies, poses, radii, the output folder
  const std::string head = q(kConfigs / "rig" / "humanoid_head.yaml");
  add(c, "rig-coverage/misspelt rig key",
      [](const fs::path& d) {
        put(d / "rig.yaml",
            replace_first(read_file(kConfigs / "rig" / "humanoid_head.yaml"), "min_range_m", "min_rnage_m"));
        return "rig-coverage --rig " + q(d / "rig.yaml") + " --out " + q(d / "out");
      },
      {"DIR/rig.yaml: lidar.min_rnage_m: unknown key"}, {"out"});
  add(c, "rig-coverage/rig name that is a path",
      [](const fs::path& d) {
        put(d / "rig.yaml", replace_first(read_file(kConfigs / "rig" / "humanoid_head.yaml"), "name: humanoid_head",
                                          "name: ../../escaped"));
        return "rig-coverage --rig " + q(d / "rig.yaml") + " --out " + q(d / "out" / "cov");
      },
      {"DIR/rig.yaml: name: '../../escaped' names a folder of the output"}, {"out", "escaped"});
  add(c, "rig-coverage/two rigs of one name",
      [head](const fs::path& d) { return "rig-coverage --rig " + head + " --rig " + head + " --out " + q(d / "out"); },
      {"humanoid_head.yaml: name: 'humanoid_head' is the name of another --rig"}, {"out"});
  add(c, "rig-coverage/unknown pose",
      [head](const fs::path& d) { return "rig-coverage --rig " + head + " --poses walk,cary --out " + q(d / "out"); },
      {"--poses: unknown pose 'cary' (did you mean 'carry'?)"}, {"out"});
  add(c, "rig-coverage/misspelt body key",
      [head](const fs::path& d) {
        put(d / "body.yaml", "name: b\nshape: {torso_widht_m: 0.3}\n");
        return "rig-coverage --rig " + head + " --body " + q(d / "body.yaml") + " --out " + q(d / "out");
      },
      {"DIR/body.yaml: shape.torso_widht_m: unknown key"}, {"out"});
  add(c, "rig-coverage/bad radius",
      [head](const fs::path& d) { return "rig-coverage --rig " + head + " --radii 0.5,x --out " + q(d / "out"); },
      {"--radii: 'x' is not a radius"}, {"out"});
  add(c, "rig-coverage/out is the user's folder",
      [head](const fs::path& d) {
        put(d / "mine" / "notes.txt", "mine");
        return "rig-coverage --rig " + head + " --force --out " + q(d / "mine");
      },
      {"DIR/mine"}, {}, {"mine/notes.txt"});
  add(c, "cli/unknown command", [](const fs::path&) { return "simulat"; },
      {"unknown command 'simulat' (did you mean 'simulate'?); commands: info, simulate"});
  add(c, "config/misspelt key", experiment("  annotate: {posse: gt}\n"),
      {"DIR/exp.yaml: stages.annotate.posse: unknown key (did you mean 'poses'?"}, {"out"});
  add(c, "cli/unknown option", [](const fs::path& d) { return "info " + q(d) + " --colour"; }, {"--colour"});
  add(c, "cli/missing option", [](const fs::path&) { return "train --config a.yaml"; }, {"--data"});
  return c;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

}  // namespace

TEST(Robustness, EveryBadInputIsExit2WithOneLineAndNoOutput) {
  const fs::path root = test::cli_temp("robustness");
  int n = 0;
  for (const Case& k : catalogue()) {
    SCOPED_TRACE(k.name);
    const fs::path dir = root / std::to_string(n++);
    fs::create_directories(dir);
    std::string args = k.setup(dir);
    args = replace_all(args, "MC", q(dir / "mc.yaml"));
    const fs::path err = root / "stderr.txt";
    const auto r = test::sh(hocc::test::hocc_exe() + " " + args + " 2>" + q(err) + " >/dev/null; echo $? >" +
                            q(root / "status.txt"));
    const int status = std::stoi(read_file(root / "status.txt"));
    const std::string e = read_file(err);
    EXPECT_EQ(status, 2) << args << "\n" << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
    EXPECT_EQ(e.rfind("hocc: error: ", 0), 0u) << e;
    for (const auto& want : k.expect) {
      const std::string w = replace_all(want, "DIR", dir.string());
      EXPECT_NE(e.find(w), std::string::npos) << "expected '" << w << "' in: " << e;
    }
    for (const auto& a : k.absent) EXPECT_FALSE(fs::exists(dir / a)) << a << " was left behind";
    for (const auto& p : k.present) EXPECT_TRUE(fs::exists(dir / p)) << p << " of the user's was deleted";
    for (const auto& f : fs::recursive_directory_iterator(dir))
      EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos) << f.path() << " left behind";
    (void)r;
  }
  EXPECT_GE(n, 60);
  fs::remove_all(root);
}

TEST(Robustness, ASecondRunInALockedOutDirIsRefused) {
  const fs::path dir = test::cli_temp("robustness_lock");
  fs::create_directories(dir);
  put(dir / "exp.yaml", "name: x\nout_dir: " + (dir / "out").string() + "\nstages:\n  simulate: {config: " +
                            (kConfigs / "data" / "home_smoke.yaml").string() + "}\n");
  const DirLock held(dir / "out", "hocc run, pid 4242");
  const auto r = test::sh(hocc::test::hocc_exe() + " run --config " + q(dir / "exp.yaml") + " 2>&1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "out").string() + ": in use by hocc run, pid 4242"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "manifest.json"));
  fs::remove_all(dir);
}

// A full disk (a 3 MB tmpfs in a private mount namespace, `unshare -rm`, so no root is needed):
// writing a dataset there, or a result file onto a disk already full, is exit 2 with one line
// naming the file and the reason, and leaves no temporary behind. PCL's own PCD writer maps its
// file into memory, and a full disk then killed `hocc simulate` with SIGBUS (data/pcd.cpp).
// A command run on a small disk of its own: a tmpfs mounted at `disk` in a private mount namespace
// (`unshare -rm`, no root needed) by `mount` ("mount -t tmpfs ... DISK"), then `prepare` (shell,
// e.g. filling it or remounting it read-only), then `hocc args`. Checks exit 2, one error line (the
// last) containing `expect`, and that the disk holds exactly `left` (ls -A) afterwards.
struct DiskRun {
  std::string name, mount, prepare, args, expect, left;
};

void run_on_own_disk(const fs::path& dir, const DiskRun& r) {
  SCOPED_TRACE(r.name);
  const std::string disk = q(dir / "disk");
  const std::string script = r.mount + " " + disk + " && " + r.prepare + hocc::test::hocc_exe() + " " + r.args + " 2>" +
                             q(dir / "err.txt") + " >/dev/null; echo $? > " + q(dir / "status.txt") + "; ls -A " +
                             disk + " > " + q(dir / "listing.txt");
  const auto sh = test::sh("unshare -rm sh -c " + q(script) + " 2>&1");
  ASSERT_EQ(sh.status, 0) << sh.output;
  const std::string e = read_file(dir / "err.txt");
  EXPECT_EQ(std::stoi(read_file(dir / "status.txt")), 2) << e;
  // One error line, the last (a stage's summary of the work done before the write may precede it).
  const size_t last = e.rfind('\n', e.size() >= 2 ? e.size() - 2 : 0);
  const std::string line = e.substr(last == std::string::npos ? 0 : last + 1);
  EXPECT_EQ(line.rfind("hocc: error: ", 0), 0u) << e;
  EXPECT_EQ(e.find("hocc: error: "), e.rfind("hocc: error: ")) << e;
  EXPECT_NE(line.find(r.expect), std::string::npos) << e;
  EXPECT_EQ(read_file(dir / "listing.txt"), r.left) << "left on the disk";
}

// A fresh folder with an empty `disk/` (the mount point), a one-clip dataset `ds/` whose two frames
// have labels, and predictions `pred/` of them.
fs::path own_disk_fixture(const std::string& tag) {
  const fs::path dir = test::cli_temp("robustness_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir / "disk");
  const fs::path gt = dataset(dir);
  for (const char* f : {"000000", "000001"}) {
    labels(gt / "c0" / f / "labels.npz");
    labels(dir / "pred" / "c0" / f / "labels.npz");
  }
  return dir;
}

// The arguments of a dataset simulated onto the fixture's disk, and of its labels' evaluation
// written there.
std::string simulate_onto_disk(const fs::path& dir) {
  return "simulate --config " + q(kConfigs / "data" / "home_smoke.yaml") + " --out " + q(dir / "disk" / "ds");
}
std::string eval_onto_disk(const fs::path& dir) {
  return "eval --gt " + q(dir / "ds") + " --pred " + q(dir / "pred") + " --out " + q(dir / "disk" / "r.json");
}

TEST(Robustness, AFullDiskIsExit2WithOneLineAndNoTemporary) {
  if (test::sh("unshare -rm true 2>&1").status != 0)
    GTEST_SKIP() << "unshare -rm (user and mount namespaces) is not available here";
  const fs::path dir = own_disk_fixture("full");
  const std::string small = "mount -t tmpfs -o size=3m tmpfs";
  run_on_own_disk(dir, {"simulate", small, "", simulate_onto_disk(dir), "No space left on device", ""});
  const std::string fill = "head -c 4M /dev/zero > " + q(dir / "disk" / "fill") + " 2>/dev/null; ";
  run_on_own_disk(dir, {"eval", small, fill, eval_onto_disk(dir), (dir / "disk" / "r.json").string(), "fill\n"});
  fs::remove_all(dir);
}

// A read-only disk: outputs onto it and a dataset on it (annotate rewrites its labels) are exit 2
// with one line naming the path, and leave the disk as it was.
TEST(Robustness, AReadOnlyDiskIsExit2WithOneLineAndNothingChanged) {
  if (test::sh("unshare -rm true 2>&1").status != 0)
    GTEST_SKIP() << "unshare -rm (user and mount namespaces) is not available here";
  const fs::path dir = own_disk_fixture("ro"), gt = dir / "ds";
  const std::string ro = "mount -t tmpfs -o size=64m,ro tmpfs";
  run_on_own_disk(dir, {"simulate", ro, "", simulate_onto_disk(dir), "Read-only file system", ""});
  run_on_own_disk(dir, {"eval", ro, "", eval_onto_disk(dir), (dir / "disk").string(), ""});
  run_on_own_disk(
      dir, {"run", ro, "cd " + q(hocc::test::source_dir()) + " && ",
            "run --config " + q(kConfigs / "experiments" / "smoke.yaml") + " --out-dir " + q(dir / "disk" / "out"),
            (dir / "disk" / "out").string() + ": cannot create the folder: Read-only file system", ""});
  // The dataset copied onto the disk, which is then made read-only: annotate cannot mark it or
  // rewrite a label, and says so naming the dataset.
  const fs::path on = dir / "disk" / "ds";
  run_on_own_disk(dir, {"annotate", "mount -t tmpfs -o size=64m tmpfs",
                        "cp -r " + q(gt) + " " + q(on) + " && mount -o remount,ro " + q(dir / "disk") + " && ",
                        "annotate --data " + q(on) + " --poses gt", on.string(), "ds\n"});
  fs::remove_all(dir);
}
