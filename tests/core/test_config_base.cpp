// The `base:` key of configs (core/config_base.h): merge rule, chains, cycles, errors, the text
// that stages hash, and the shipped configs that use it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/config_base.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using hocc::ConfigNode;
using hocc::test::error_of;

namespace {

class ConfigBase : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hocc_test_config_base_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "sub");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

std::string src(const std::string& rel) { return hocc::test::source_dir() + "/" + rel; }

}  // namespace

TEST(MergeConfig, MapsMergeKeyByKeyScalarsAndListsReplace) {
  const YAML::Node base = YAML::Load("a: 1\nm: {x: 1, y: [1, 2], z: {p: 1}}\nl: [1, 2, 3]\n");
  const YAML::Node over = YAML::Load("l: [9]\nm: {y: [7], z: {q: 2}, w: 5}\nb: 2\n");
  const YAML::Node out = hocc::merge_config(base, over);
  EXPECT_EQ(YAML::Dump(out), "a: 1\nm: {x: 1, y: [7], z: {p: 1, q: 2}, w: 5}\nl: [9]\nb: 2");
  // Inputs untouched.
  EXPECT_EQ(YAML::Dump(base), "a: 1\nm: {x: 1, y: [1, 2], z: {p: 1}}\nl: [1, 2, 3]");
}

TEST_F(ConfigBase, ChainResolvesRelativeToEachFile) {
  write("root.yaml", "name: root\ngrid: {voxel_m: 0.1, dims: [4, 4, 2]}\nseed: 1\n");
  write("sub/mid.yaml", "base: ../root.yaml\nseed: 2\ngrid: {voxel_m: 0.2}\n");
  const fs::path top = write("top.yaml", "base: sub/mid.yaml\nname: top\n");
  const ConfigNode n = ConfigNode::load_file(top);
  EXPECT_EQ(n.get<std::string>("name"), "top");
  EXPECT_EQ(n.get<int>("seed"), 2);
  const ConfigNode g = n.child("grid");
  EXPECT_DOUBLE_EQ(g.get<double>("voxel_m"), 0.2);
  EXPECT_EQ(g.get<std::vector<int>>("dims"), (std::vector<int>{4, 4, 2}));
  g.finish();
  EXPECT_FALSE(n.has("base"));
  EXPECT_NO_THROW(n.finish());  // `base` is not an unknown key of the reader
  EXPECT_EQ(n.keys(), (std::vector<std::string>{"name", "grid", "seed"}));
}

TEST_F(ConfigBase, ParseTakesBaseRelativeToSource) {
  write("root.yaml", "a: 1\nb: 2\n");
  const ConfigNode n = ConfigNode::parse("base: root.yaml\nb: 3\n", (dir_ / "x.yaml").string());
  EXPECT_EQ(n.get<int>("a"), 1);
  EXPECT_EQ(n.get<int>("b"), 3);
}

TEST_F(ConfigBase, ErrorsNameTheFileAndItsBases) {
  const fs::path missing = write("missing.yaml", "base: nowhere.yaml\na: 1\n");
  const std::string e1 = error_of([&] { ConfigNode::load_file(missing); });
  EXPECT_NE(e1.find(missing.string()), std::string::npos) << e1;
  EXPECT_NE(e1.find("nowhere.yaml' not found"), std::string::npos) << e1;

  write("a.yaml", "base: b.yaml\n");
  const fs::path b = write("b.yaml", "base: a.yaml\n");
  const std::string e2 = error_of([&] { ConfigNode::load_file(b); });
  EXPECT_NE(e2.find("cycle"), std::string::npos) << e2;

  const fs::path bad = write("bad.yaml", "base: [x]\n");
  EXPECT_NE(error_of([&] { ConfigNode::load_file(bad); }).find("base: expected the name of a config file"),
            std::string::npos);

  write("broken.yaml", "a: [1\n");
  const fs::path viabroken = write("viabroken.yaml", "base: broken.yaml\n");
  const std::string e3 = error_of([&] { ConfigNode::load_file(viabroken); });
  EXPECT_NE(e3.find("broken.yaml: invalid YAML"), std::string::npos) << e3;
  EXPECT_NE(e3.find("via base of " + viabroken.string()), std::string::npos) << e3;

  // A key that came from the base: the error names the file read and its base.
  write("typed.yaml", "seed: many\n");
  const fs::path top = write("top.yaml", "base: typed.yaml\n");
  const std::string e4 = error_of([&] { ConfigNode::load_file(top).get<int>("seed"); });
  EXPECT_NE(e4.find(top.string() + " (base " + (dir_ / "typed.yaml").string() + "): seed"), std::string::npos) << e4;
}

// A base (or a config) that is a folder (libFuzzer: `base: /` escaped as std::ios_base::failure
// from yaml-cpp's file reader): an InputError naming the folder, whichever reader meets it.
TEST_F(ConfigBase, AFolderIsNotAConfigFile) {
  for (const std::string& base : {std::string("/"), std::string("sub")}) {
    const fs::path f = write("folder_base.yaml", "base: " + base + "\na: 1\n");
    EXPECT_THROW(ConfigNode::load_file(f), hocc::InputError) << base;
    EXPECT_THROW(hocc::resolve_config_text(f), hocc::InputError) << base;
    const std::string e = error_of([&] { hocc::resolve_config_text(f); });
    EXPECT_EQ(e.rfind(f.string() + ": base '", 0), 0u) << e;
    EXPECT_NE(e.find("' is a folder, not a config file"), std::string::npos) << e;
  }
  EXPECT_THROW(ConfigNode::load_file(dir_ / "sub"), hocc::InputError);
  EXPECT_EQ(error_of([&] { hocc::read_file(dir_ / "sub"); }), (dir_ / "sub").string() + ": is a folder, not a file");
}

TEST_F(ConfigBase, TextIsTheFilesBytesWithoutBaseAndTheMergedDocumentWithIt) {
  const std::string plain = "# a comment the bytes keep\na:   1   # spacing kept\n";
  const fs::path p = write("plain.yaml", plain);
  EXPECT_EQ(hocc::resolve_config_text(p), plain);

  write("root.yaml", "a: 1\nm: {x: 1}\n");
  const fs::path top = write("top.yaml", "base: root.yaml\nm: {y: 2}\n");
  const std::string text = hocc::resolve_config_text(top);
  EXPECT_EQ(text.rfind("# top.yaml over root.yaml (base: merged by hocc)\n", 0), 0u) << text;
  // The same files elsewhere give the same text.
  fs::create_directories(dir_ / "moved");
  fs::copy_file(dir_ / "root.yaml", dir_ / "moved" / "root.yaml");
  fs::copy_file(top, dir_ / "moved" / "top.yaml");
  EXPECT_EQ(hocc::resolve_config_text(dir_ / "moved" / "top.yaml"), text);
  EXPECT_EQ(text.find("\nbase:"), std::string::npos) << text;  // the merged document has no base key
  EXPECT_EQ(YAML::Dump(YAML::Load(text)), YAML::Dump(ConfigNode::load_file(top).yaml()));
  EXPECT_NE(error_of([&] { hocc::resolve_config_text(dir_ / "none.yaml"); }).find("config file not found"),
            std::string::npos);
}

// The shipped configs written as differences: what a reader sees is the full document.
TEST(ShippedConfigBase, HomeSmokeIsHomeQuickWithItsDifferences) {
  const ConfigNode smoke = ConfigNode::load_file(src("configs/data/home_smoke.yaml"));
  const ConfigNode quick = ConfigNode::load_file(src("configs/data/home_quick.yaml"));
  EXPECT_EQ(smoke.get<std::string>("name"), "home_smoke");
  EXPECT_DOUBLE_EQ(smoke.child("images").get<double>("scale"), 0.125);
  EXPECT_EQ(smoke.child("images").get<std::string>("format"), "png");
  EXPECT_EQ(smoke.child("clips").get<int>("train"), 1);
  EXPECT_EQ(smoke.child("clips").get<int>("frames"), 4);
  EXPECT_EQ(YAML::Dump(smoke.yaml()["scene"]), YAML::Dump(quick.yaml()["scene"]));
  EXPECT_EQ(smoke.keys(), quick.keys());
}

TEST(ShippedConfigBase, AblationsShareTheMainQuickStages) {
  const ConfigNode main = ConfigNode::load_file(src("configs/experiments/main_quick.yaml"));
  for (const char* f : {"ablation_modality", "ablation_frames", "ablation_distortion"}) {
    const ConfigNode a = ConfigNode::load_file(src(std::string("configs/experiments/") + f + ".yaml"));
    EXPECT_EQ(a.get<std::string>("name"), f);
    EXPECT_EQ(a.child("stages").keys(), main.child("stages").keys()) << f;
    for (const char* st : {"simulate", "annotate", "predict", "eval", "report"})
      EXPECT_EQ(YAML::Dump(a.yaml()["stages"][st]), YAML::Dump(main.yaml()["stages"][st])) << f << " " << st;
    EXPECT_NE(YAML::Dump(a.yaml()["stages"]["models"]), YAML::Dump(main.yaml()["stages"]["models"])) << f;
  }
}
