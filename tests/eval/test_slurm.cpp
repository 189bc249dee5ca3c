// hocc run --executor slurm on a real single-node Slurm cluster (slurm_cluster.h): the smoke
// experiment's results equal the local executor's byte for byte, a second run is all cached and a
// sharded evaluation merges to the same metrics, in an experiment and as `hocc eval --shards`
// alone; a failed job, a cancelled job and Ctrl-C stop the
// run with the job's id, its log and a non-zero status; a job's resources reach sbatch.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

#include "common/cli_util.h"
#include "core/atomic_file.h"
#include "eval/slurm_cluster.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;
using test::sh;

namespace {

const std::string kSource = hocc::test::source_dir();

std::string run_cmd(const std::string& exp, const fs::path& out, const std::string& extra) {
  return "cd " + kSource + " && " + hocc::test::hocc_exe() + " run --config " + exp + " --out-dir " + out.string() +
         " " + extra + " 2>&1";
}

// The bytes of every result-*.json in `out`, by name.
std::map<std::string, std::string> results(const fs::path& out) {
  std::map<std::string, std::string> r;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().filename().string().rfind("result-", 0) == 0 && e.path().extension() == ".json")
      r[e.path().filename().string()] = read_file(e.path());
  return r;
}

// An experiment of the smoke dataset whose model config has an unknown key: its train job fails.
fs::path bad_experiment(const fs::path& dir) {
  fs::create_directories(dir);
  write_file_atomically(dir / "bad.yaml",
                        read_file(kSource + "/configs/models/humanoidocc_small.yaml") + "bogus_key: 1\n");
  write_file_atomically(dir / "exp.yaml", "name: bad\nout_dir: " + (dir / "out").string() +
                                              "\nstages:\n  simulate: {config: " + kSource +
                                              "/configs/data/home_smoke.yaml}\n  annotate: {poses: gt}\n"
                                              "  train: {config: " +
                                              (dir / "bad.yaml").string() +
                                              ", max_steps: 2}\n  predict: {split: val}\n"
                                              "  eval: {preset: humanoid}\n");
  return dir / "exp.yaml";
}

// What squeue still lists once cancelled jobs have had up to 20 s to finish completing (state CG
// right after scancel, longer on a loaded machine).
std::string queue_after_cancel() {
  std::string q;
  for (int i = 0; i < 100; ++i) {
    q = sh("squeue -h 2>&1").output;
    if (q.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return q;
}

// `hocc run` of the smoke experiment through Slurm in the background, its output in a log.
struct BackgroundRun {
  fs::path dir, log, rc, pid;
  explicit BackgroundRun(const fs::path& d) : dir(d), log(d / "run.log"), rc(d / "rc"), pid(d / "pid") {
    fs::create_directories(dir);
    sh("(cd " + kSource + " && " + hocc::test::hocc_exe() + " run --config " + kSource +
       "/configs/experiments/smoke.yaml --out-dir " + (dir / "out").string() + " --executor slurm > " + log.string() +
       " 2>&1 & echo $! > " + pid.string() + "; wait $!; echo $? > " + rc.string() + ") > /dev/null 2>&1 &");
  }
  std::string text() const { return fs::exists(log) ? read_file(log) : ""; }
  // Waits up to 60 s for a line matching `re`; its first group, "" when none came.
  std::string wait_for(const std::string& re) const {
    std::smatch m;
    for (int i = 0; i < 600; ++i) {
      const std::string t = text();
      if (std::regex_search(t, m, std::regex(re))) return m.size() > 1 ? m[1].str() : m[0].str();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return "";
  }
  // Waits up to 60 s for hocc run to end; its exit status, -1 when it did not end.
  int status() const {
    for (int i = 0; i < 600 && !fs::exists(rc); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return fs::exists(rc) ? std::stoi(read_file(rc)) : -1;
  }
};

}  // namespace

TEST(Slurm, TheSmokeExperimentMatchesTheLocalRunByteForByteIsCachedAndEvaluatesInShardsExactly) {
  const test::LocalSlurm cluster;
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const fs::path out = test::temp_dir("slurm_smoke");
  const std::string exp = kSource + "/configs/experiments/smoke.yaml";
  const auto local = sh(run_cmd(exp, out, ""));
  ASSERT_EQ(local.status, 0) << local.output;
  const auto local_results = results(out);
  ASSERT_EQ(local_results.size(), 1u);

  const auto slurm = sh(run_cmd(exp, out, "--executor slurm --force"));
  ASSERT_EQ(slurm.status, 0) << slurm.output;
  for (const char* st : {"simulate", "annotate", "train", "predict", "eval", "report"})
    EXPECT_TRUE(std::regex_search(
        slurm.output, std::regex(std::string("hocc run: ") + st + " +submitted as Slurm job [0-9]+ \\(log: ")))
        << st << "\n"
        << slurm.output;
  EXPECT_EQ(results(out), local_results) << "the Slurm run's results differ from the local run's";
  EXPECT_EQ(slurm.output.find("Slurm jobs:"), std::string::npos) << "a live count in a log";
  const std::string last = slurm.output.substr(slurm.output.rfind('\n', slurm.output.size() - 2) + 1);
  EXPECT_NE(last.find("/index.html"), std::string::npos) << slurm.output;

  const auto again = sh(run_cmd(exp, out, "--executor slurm"));
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(again.output.find("submitted"), std::string::npos) << "a stage ran again:\n" << again.output;

  // The evaluation in 2 shards side by side and their merge: the same metrics, exactly.
  std::string text = read_file(exp);
  const std::string preset = "    preset: humanoid\n";
  ASSERT_NE(text.find(preset), std::string::npos);
  text.replace(text.find(preset), preset.size(), preset + "    shards: 2\n");
  write_file_atomically(out / "sharded.yaml", text);
  const std::string result = local_results.begin()->first;
  fs::remove(out / (result + ".done"));
  const auto sharded = sh(run_cmd((out / "sharded.yaml").string(), out, "--executor slurm"));
  ASSERT_EQ(sharded.status, 0) << sharded.output;
  // The shards are one job array, the merge a job after it.
  std::smatch shard;
  EXPECT_TRUE(std::regex_search(sharded.output, shard,
                                std::regex("eval.shard0 submitted as Slurm job ([0-9]+)_0 [^]*"
                                           "eval.shard1 submitted as Slurm job ([0-9]+)_1 [^]*"
                                           "eval     submitted as Slurm job [0-9]+ ")))
      << sharded.output;
  EXPECT_EQ(shard[1], shard[2]) << sharded.output;
  const auto a = nlohmann::json::parse(local_results.begin()->second);
  const auto b = nlohmann::json::parse(read_file(out / result));
  for (const char* k : {"mIoU", "RayIoU", "geometric_IoU", "IoU", "RayIoU_per_class", "counts", "ci95"})
    EXPECT_EQ(a[k], b[k]) << k;
  EXPECT_EQ(b["merged_from"].size(), 2u);

  // `hocc eval --shards` alone, as Slurm jobs and locally: the same metrics again, and nothing
  // written beside the result file (shards, logs and markers in --work-dir).
  fs::path data, pred;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("data-", 0) == 0) data = e.path();
    if (n.rfind("pred-", 0) == 0) pred = e.path();
  }
  ASSERT_FALSE(data.empty() || pred.empty());
  for (const std::string executor : {"slurm", "local"}) {
    const fs::path res = out / ("alone-" + executor) / "result.json";
    fs::create_directories(res.parent_path());
    const auto alone = sh(hocc::test::hocc_exe() + " eval --gt " + data.string() + " --pred " + pred.string() +
                          " --split val --preset humanoid --out " + res.string() + " --shards 3 --work-dir " +
                          (out / ("work-" + executor)).string() + " --executor " + executor + " 2>&1");
    ASSERT_EQ(alone.status, 0) << alone.output;
    EXPECT_NE(alone.output.find("hocc eval: eval.shard2"), std::string::npos) << alone.output;
    EXPECT_EQ(alone.output.find("hocc run"), std::string::npos) << alone.output;
    EXPECT_NE(alone.output.find("wrote " + res.string()), std::string::npos) << alone.output;
    const auto c = nlohmann::json::parse(read_file(res));
    for (const char* k : {"mIoU", "RayIoU", "geometric_IoU", "IoU", "RayIoU_per_class", "counts", "ci95"})
      EXPECT_EQ(a[k], c[k]) << executor << ": " << k;
    EXPECT_EQ(c["merged_from"].size(), 3u);
    size_t beside = 0;
    for (const auto& e : fs::directory_iterator(res.parent_path())) beside += e.path() != res;
    EXPECT_EQ(beside, 0u) << executor;
  }
  const auto no_work = sh(hocc::test::hocc_exe() + " eval --gt " + data.string() + " --pred " + pred.string() +
                          " --out " + (out / "x.json").string() + " --shards 2 2>&1");
  EXPECT_EQ(no_work.status, 2) << no_work.output;
  EXPECT_NE(no_work.output.find("--shards 2 needs --work-dir DIR"), std::string::npos) << no_work.output;
  EXPECT_FALSE(fs::exists(out / "x.json"));
  fs::remove_all(out);
}

// Two models: their trainings are one job array of two tasks (1 CPU each, so both run at once on
// the 2-CPU node), each with its own log and the torch threads of its allocation.
TEST(Slurm, TheModelsTrainAsOneJobArrayWithTheExperimentsResourcesAndThreadsThatFollowThem) {
  const test::LocalSlurm cluster;
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const fs::path dir = test::temp_dir("slurm_res");
  fs::create_directories(dir);
  const std::string model = kSource + "/configs/models/humanoidocc_small.yaml";
  write_file_atomically(dir / "exp.yaml", "name: res\nout_dir: " + (dir / "out").string() +
                                              "\nstages:\n  simulate: {config: " + kSource +
                                              "/configs/data/home_smoke.yaml}\n  annotate: {poses: gt}\n"
                                              "  models:\n    - {name: a, config: " +
                                              model + "}\n    - {name: b, config: " + model +
                                              ", override: {seed: 1}}\n"
                                              "slurm:\n  train: {cpus: 1, time: '0:30:00'}\n");
  const auto r = sh(run_cmd((dir / "exp.yaml").string(), dir / "out", "--executor slurm"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::smatch a, b;
  ASSERT_TRUE(
      std::regex_search(r.output, a, std::regex("train\\[a\\] submitted as Slurm job ([0-9]+)_0 \\(log: (\\S+)\\)")))
      << r.output;
  ASSERT_TRUE(
      std::regex_search(r.output, b, std::regex("train\\[b\\] submitted as Slurm job ([0-9]+)_1 \\(log: (\\S+)\\)")))
      << r.output;
  EXPECT_EQ(a[1], b[1]) << "the trainings are not one array";
  EXPECT_NE(a[2], b[2]);
  for (const auto* m : {&a, &b})  // each task's own log, and its status beside it
    EXPECT_EQ(read_file((*m)[2].str() + ".status").substr(0, 2), "0 ") << (*m)[2];
  std::vector<int> seeds;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    if (e.path().filename().string().rfind("run-", 0) == 0) {
      const auto t = nlohmann::json::parse(read_file(e.path() / "train.json"));
      EXPECT_EQ(t["threads"], 1) << "the job's torch threads are not its 1 CPU";
      seeds.push_back(t["seed"].get<int>());
    }
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(seeds, (std::vector<int>{0, 1})) << r.output;
  fs::remove_all(dir);
}

TEST(Slurm, AFailedJobStopsTheRunWithItsJobIdLogAndErrorAndCancelsTheRest) {
  const test::LocalSlurm cluster;
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const fs::path dir = test::temp_dir("slurm_bad");
  // On a terminal (script(1) gives it one), with a live count of the jobs.
  const std::string cmd = run_cmd(bad_experiment(dir).string(), dir / "out", "--executor slurm");
  const auto r = sh("env -u CI script -qec \"" + cmd + "\" /dev/null");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("\r\033[Khocc run: Slurm jobs: "), std::string::npos) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.output, m, std::regex("stage 'train' failed with exit status 2 \\[Slurm job ([0-9]+), log (\\S+)\\]")))
      << r.output;
  EXPECT_TRUE(fs::exists(m[2].str()));
  EXPECT_NE(r.output.find("its log ends: hocc: error: " + (dir / "bad.yaml").string() + ": bogus_key: unknown key"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(queue_after_cancel(), "") << "the jobs after the failed one were left queued";
  fs::remove_all(dir);
}

TEST(Slurm, ACancelledJobStopsTheRunWithStatus130) {
  const test::LocalSlurm cluster;
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const BackgroundRun run(test::temp_dir("slurm_cancel"));
  // Cancel the training job as soon as it is queued (it waits for simulate and annotate).
  const std::string job = run.wait_for("train +submitted as Slurm job ([0-9]+)");
  ASSERT_FALSE(job.empty()) << run.text();
  EXPECT_EQ(sh("scancel " + job + " 2>&1").status, 0);
  EXPECT_EQ(run.status(), 130) << run.text();
  const std::string text = run.text();
  EXPECT_NE(text.find("stage 'train' failed with exit status 130 [Slurm job " + job), std::string::npos) << text;
  EXPECT_NE(text.find("CANCELLED"), std::string::npos) << text;
  EXPECT_EQ(queue_after_cancel(), "");
  fs::remove_all(run.dir);
}

TEST(Slurm, CtrlCWhileWaitingCancelsEveryJobItSubmitted) {
  const test::LocalSlurm cluster;
  ASSERT_TRUE(cluster.up()) << cluster.error();
  const BackgroundRun run(test::temp_dir("slurm_sigint"));
  ASSERT_FALSE(run.wait_for("eval +submitted as Slurm job").empty()) << run.text();
  ASSERT_EQ(sh("kill -INT $(cat " + run.pid.string() + ")").status, 0);
  EXPECT_EQ(run.status(), 130) << run.text();
  EXPECT_NE(run.text().find("hocc run: interrupted: cancelling 5 Slurm jobs"), std::string::npos) << run.text();
  EXPECT_EQ(queue_after_cancel(), "") << "jobs were left queued after Ctrl-C";
  fs::remove_all(run.dir);
}
