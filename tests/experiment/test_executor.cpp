// The local executor with a fake launcher: each "stage" writes a stand-in of its output, so the
// cache, the build check, the gate's exit 1 and failures are tested without any subcommand.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <map>

#include "core/atomic_file.h"
#include "core/dir_lock.h"
#include "core/error.h"
#include "eval/experiment/executor.h"
#include "eval/experiment/experiment.h"

namespace fs = std::filesystem;
using namespace hocc;
using namespace hocc::experiment;

namespace {

struct Fixture {
  fs::path dir;
  Plan plan;
  std::vector<std::string> launched;                     // stage names, in launch order
  std::map<std::string, int> status;                     // exit status by stage kind (default 0)
  std::map<std::string, std::vector<std::string>> args;  // the arguments each stage was launched with

  Fixture(const std::string& tag, bool gate = true) {
    dir = fs::temp_directory_path() / ("hocc_executor_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    write_file_atomically(dir / "data.yaml", "seed: 7\n");
    write_file_atomically(dir / "model.yaml", "model: humanoidocc\n");
    write_file_atomically(dir / "gate.yaml", "checks: []\n");
    write_file_atomically(dir / "baseline.json", "{}\n");
    const std::string d = dir.string();
    write_file_atomically(
        dir / "exp.yaml",
        "name: fake\nout_dir: " + d + "/out\nstages:\n  simulate: {config: " + d +
            "/data.yaml}\n"
            "  annotate: {poses: gt}\n  train: {config: " +
            d +
            "/model.yaml}\n"
            "  predict: {}\n  eval: {}\n" +
            (gate ? "  gate: {config: " + d + "/gate.yaml, baseline: " + d + "/baseline.json}\n" : "") +
            "  report: {}\n");
    plan = plan_experiment(parse_experiment((dir / "exp.yaml").string()), {{}, dir});
  }
  ~Fixture() { fs::remove_all(dir); }

  // Pretends to run a stage: its output appears (a folder, or a file for .json outputs).
  int fake(const Stage& s) {
    launched.push_back(s.name);
    args[s.name] = s.args;
    if (s.needs_manifest) {
      EXPECT_TRUE(fs::exists(plan.manifest)) << "the report ran before its manifest was written";
    }
    const int rc = status.count(s.kind) ? status[s.kind] : 0;
    if (s.keep_output) return rc;  // annotate: its output is the marker the executor writes
    if (s.out.extension() == ".json") write_file_atomically(s.out, "{}\n");
    else fs::create_directories(s.out);
    if (s.kind == "report") write_file_atomically(s.out / "index.html", "<html></html>\n");
    if (!s.resume_from.empty() && rc != 0) write_file_atomically(s.resume_from, "state\n");  // killed mid-way
    return rc;
  }

  RunResult run(const std::string& build, bool force = false, bool reuse_stale = false, std::string* log = nullptr) {
    RunOptions o;
    o.build_id = build;
    o.force = force;
    o.reuse_stale = reuse_stale;
    o.launch = [this](const Stage& s) { return fake(s); };
    launched.clear();
    testing::internal::CaptureStderr();
    const RunResult r = StageExecutor(o).run(plan);
    const std::string err = testing::internal::GetCapturedStderr();
    if (log) *log = err;
    return r;
  }

  std::vector<std::string> all() const {
    std::vector<std::string> n;
    for (const auto& s : plan.stages) n.push_back(s.name);
    return n;
  }
};

}  // namespace

TEST(LocalExecutor, RunsEveryStageThenReusesThemForTheSameBuild) {
  Fixture f("cache");
  std::string log;
  RunResult r = f.run("build-a", false, false, &log);
  EXPECT_EQ(r.status, 0);
  EXPECT_FALSE(r.stage_failed || r.gate_failed);
  EXPECT_EQ(f.launched, f.all());
  EXPECT_EQ(r.output, fs::absolute(f.plan.stages.back().out / "index.html"));
  EXPECT_NE(log.find("hocc run: simulate running: hocc simulate --config "), std::string::npos) << log;
  EXPECT_NE(log.find("hocc run: train    done in "), std::string::npos) << log;
  for (const Stage& s : f.plan.stages) {
    ASSERT_TRUE(fs::exists(s.done)) << s.name;
    const auto m = nlohmann::json::parse(read_file(s.done));
    EXPECT_EQ(m["stage"], s.name);
    EXPECT_EQ(m["build"], "build-a");
  }
  const auto timings = nlohmann::json::parse(read_file(f.plan.out_dir / "timings.json"));
  EXPECT_EQ(timings.size(), f.plan.stages.size());
  EXPECT_EQ(timings["train"]["hash"], f.plan.stages[2].hash);
  const auto manifest = nlohmann::json::parse(read_file(f.plan.manifest));
  EXPECT_EQ(manifest["format"], "hocc-report-manifest/1");
  EXPECT_EQ(manifest["runs"].size(), 1u);  // the fake result exists

  r = f.run("build-a", false, false, &log);
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(f.launched.empty()) << f.launched.front() << " ran again";
  EXPECT_NE(log.find("hocc run: simulate cached ("), std::string::npos) << log;
  EXPECT_EQ(r.output, fs::absolute(f.plan.stages.back().out / "index.html"));
  // The cached stages keep the seconds they took, for the report's timings.
  EXPECT_TRUE(nlohmann::json::parse(read_file(f.plan.out_dir / "timings.json"))["train"]["cached"].get<bool>());

  EXPECT_EQ(f.run("build-a", /*force=*/true).status, 0);
  EXPECT_EQ(f.launched, f.all());
}

TEST(LocalExecutor, AStageMadeByAnotherBuildRunsAgainUnlessStaleIsReused) {
  Fixture f("stale");
  ASSERT_EQ(f.run("build-a").status, 0);
  std::string log;
  EXPECT_EQ(f.run("build-b", false, false, &log).status, 0);
  EXPECT_EQ(f.launched, f.all());
  EXPECT_NE(log.find("hocc run: train    made by another hocc build: running it again"), std::string::npos) << log;
  EXPECT_EQ(nlohmann::json::parse(read_file(f.plan.stages[2].done))["build"], "build-b");
  // Only the stage whose marker is another build's runs again.
  write_file_atomically(f.plan.stages[3].done, "{\"stage\": \"predict\", \"seconds\": 1, \"build\": \"build-a\"}\n");
  EXPECT_EQ(f.run("build-b").status, 0);
  EXPECT_EQ(f.launched, std::vector<std::string>{"predict"});
  EXPECT_EQ(f.run("build-c", false, /*reuse_stale=*/true).status, 0);
  EXPECT_TRUE(f.launched.empty());
}

TEST(LocalExecutor, AFailedGateStillWritesTheReportAndGivesStatus1) {
  Fixture f("gate");
  f.status["gate"] = 1;
  std::string log;
  RunResult r = f.run("b", false, false, &log);
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(r.gate_failed);
  EXPECT_FALSE(r.stage_failed);
  EXPECT_EQ(f.launched, f.all());
  EXPECT_NE(log.find("hocc run: gate     FAILED in "), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(f.plan.stages[5].done)) << "a failed gate must run again next time";
  EXPECT_EQ(r.output, fs::absolute(f.plan.stages.back().out / "index.html"));
  r = f.run("b");
  EXPECT_EQ(f.launched, std::vector<std::string>{"gate"});  // the report's key covers the gate's, not its outcome
  EXPECT_EQ(r.status, 1);
}

TEST(LocalExecutor, AFailedStageEndsTheChainWithItsStatus) {
  Fixture f("fail", /*gate=*/false);
  f.status["predict"] = 3;
  std::string log;
  const RunResult r = f.run("b", false, false, &log);
  EXPECT_EQ(r.status, 3);
  EXPECT_TRUE(r.stage_failed);
  EXPECT_EQ(f.launched, (std::vector<std::string>{"simulate", "annotate", "train", "predict"}));
  EXPECT_NE(log.find("hocc run: stage 'predict' failed with exit status 3"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(f.plan.stages[3].done));
}

TEST(LocalExecutor, AFailedRerunKeepsTheFileItWouldHaveReplaced) {
  // A file output (RESULT.json) is written atomically by its command, so the executor leaves the
  // old one in place until then: `hocc eval --shards` whose merge fails keeps the user's result.
  // Its marker goes, so that the next run does not take the old file for this run's.
  Fixture f("keep_file", /*gate=*/false);
  ASSERT_EQ(f.run("b").status, 0);
  const auto eval =
      std::find_if(f.plan.stages.begin(), f.plan.stages.end(), [](const Stage& s) { return s.kind == "eval"; });
  ASSERT_NE(eval, f.plan.stages.end());
  ASSERT_EQ(eval->out.extension(), ".json");
  write_file_atomically(eval->out, "{\"old\": 1}\n");
  RunOptions o;
  o.build_id = "b";
  o.force = true;
  o.launch = [&](const Stage& s) { return s.kind == "eval" ? 3 : f.fake(s); };
  testing::internal::CaptureStderr();
  const RunResult r = StageExecutor(o).run(f.plan);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(read_file(eval->out), "{\"old\": 1}\n");
  EXPECT_FALSE(fs::exists(eval->done));  // the next run evaluates again
}

TEST(LocalExecutor, StopsBeforeAStageThisBuildCannotRun) {
  Fixture f("missing", /*gate=*/false);
  RunOptions o;
  o.build_id = "b";
  o.available = [](const std::string& kind) { return kind != "train"; };
  o.launch = [&f](const Stage& s) { return f.fake(s); };
  testing::internal::CaptureStderr();
  const RunResult r = StageExecutor(o).run(f.plan);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(f.launched, (std::vector<std::string>{"simulate", "annotate"}));
  EXPECT_EQ(r.output, fs::absolute(f.plan.stages[1].out));
  EXPECT_NE(log.find("hocc run: stage 'train' is not part of this build; stopping"), std::string::npos) << log;
}

TEST(LocalExecutor, WritesTheGeneratedConfigsFirst) {
  Fixture f("files");
  f.plan.files.push_back({f.plan.out_dir / "configs" / "x.yaml", "model: humanoidocc\n"});
  ASSERT_EQ(f.run("b").status, 0);
  EXPECT_EQ(read_file(f.plan.out_dir / "configs" / "x.yaml"), "model: humanoidocc\n");
}

TEST(LocalExecutor, OneRunPerOutDirAndTemporariesOfKilledRunsAreRemoved) {
  Fixture f("lock");
  {
    const DirLock other(f.plan.out_dir, "hocc run, pid 4242");
    try {
      RunOptions o;
      o.build_id = "build-a";
      o.launch = [&f](const Stage& s) { return f.fake(s); };
      StageExecutor(o).run(f.plan);
      ADD_FAILURE() << "a second run in a locked out dir was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("in use by hocc run, pid 4242"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(f.launched.empty());
  }
  // A killed stage's staging folder ("<out>.tmp.<pid>" of a dead process) is swept on the next run.
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) _exit(0);
  int status = 0;
  ::waitpid(dead, &status, 0);
  const fs::path stale = f.plan.out_dir / ("data-0.tmp." + std::to_string(dead));
  write_file_atomically(stale / "x.png", "x");
  std::string log;
  EXPECT_EQ(f.run("build-a", false, false, &log).status, 0);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_NE(log.find("removed 1 temporaries of killed runs"), std::string::npos) << log;
}

TEST(LocalExecutor, AnInterruptedTrainingContinuesFromItsCheckpointInTheSameBuild) {
  Fixture f("resume", /*gate=*/false);
  const Stage& train = f.plan.stages[2];
  ASSERT_EQ(train.kind, "train");
  ASSERT_EQ(train.resume_from, train.out / "checkpoint.pt");
  const auto has_resume = [&f] {
    const auto& a = f.args["train"];
    return std::find(a.begin(), a.end(), "--resume") != a.end();
  };
  f.status["train"] = 130;  // killed after a checkpoint
  RunResult r = f.run("build-a");
  EXPECT_EQ(r.status, 130);
  EXPECT_FALSE(has_resume());
  EXPECT_EQ(nlohmann::json::parse(read_file(started_marker(train)))["build"], "build-a");
  write_file_atomically(train.out / "loss.csv", "step\n");  // what the half-run wrote

  // Same build: continued, its output kept.
  std::string log;
  r = f.run("build-a", false, false, &log);
  EXPECT_EQ(r.status, 130);
  EXPECT_TRUE(has_resume());
  EXPECT_TRUE(fs::exists(train.out / "loss.csv"));
  EXPECT_NE(log.find("hocc run: train    resuming: hocc train --config "), std::string::npos) << log;

  // Another build: started over from an empty folder; with --reuse-stale-cache: continued.
  r = f.run("build-b", false, false, &log);
  EXPECT_FALSE(has_resume());
  EXPECT_FALSE(fs::exists(train.out / "loss.csv"));
  EXPECT_NE(log.find("hocc run: train    was interrupted in another hocc build: starting it over"), std::string::npos)
      << log;
  const auto started = nlohmann::json::parse(read_file(started_marker(train)));
  EXPECT_EQ(started["build"], "build-b");
  EXPECT_TRUE(started["seconds"].is_number()) << started.dump();  // the killed sitting's
  // The sittings add up in the .done marker.
  write_file_atomically(started_marker(train), "{\"stage\": \"train\", \"build\": \"build-b\", \"seconds\": 100}\n");
  f.status.clear();
  r = f.run("build-c", false, /*reuse_stale=*/true);
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(has_resume());
  ASSERT_TRUE(fs::exists(train.done));
  EXPECT_GE(nlohmann::json::parse(read_file(train.done))["seconds"].get<double>(), 100.0);

  // --force starts over even from a checkpoint of this build.
  write_file_atomically(train.resume_from, "state\n");
  EXPECT_EQ(f.run("build-c", /*force=*/true).status, 0);
  EXPECT_FALSE(has_resume());
  EXPECT_FALSE(fs::exists(train.resume_from));
}

// What `hocc run --plan` shows: the same rules as run(), read without writing anything.
TEST(LocalExecutor, StatusSaysWhatARunWouldDoWithEachStage) {
  Fixture f("status", /*gate=*/false);
  const auto status = [&f](const std::string& build, size_t i, bool reuse_stale = false) {
    RunOptions o;
    o.build_id = build;
    o.reuse_stale = reuse_stale;
    return StageExecutor(o).status(f.plan.stages[i]);
  };
  const size_t train = 2;
  ASSERT_EQ(f.plan.stages[train].kind, "train");
  EXPECT_EQ(status("build-a", train).what, StageStatus::kRun);
  EXPECT_FALSE(fs::exists(f.plan.out_dir)) << "status wrote the out dir";
  ASSERT_EQ(f.run("build-a").status, 0);
  write_file_atomically(f.plan.stages[train].done,
                        "{\"stage\": \"train\", \"seconds\": 12.5, \"build\": \"build-a\"}\n");
  StageStatus st = status("build-a", train);
  EXPECT_EQ(st.what, StageStatus::kCached);
  EXPECT_DOUBLE_EQ(st.seconds, 12.5);
  EXPECT_TRUE(st.note.empty());
  st = status("build-b", train);
  EXPECT_EQ(st.what, StageStatus::kRun);
  EXPECT_NE(st.note.find("made by another hocc build"), std::string::npos) << st.note;
  EXPECT_EQ(status("build-b", train, /*reuse_stale=*/true).what, StageStatus::kCached);
  // Interrupted after a checkpoint: resumed by its own build, started over by another.
  fs::remove(f.plan.stages[train].done);
  f.status["train"] = 130;
  ASSERT_EQ(f.run("build-a").status, 130);
  EXPECT_EQ(status("build-a", train).what, StageStatus::kResume);
  st = status("build-b", train);
  EXPECT_EQ(st.what, StageStatus::kRun);
  EXPECT_NE(st.note.find("interrupted in another hocc build"), std::string::npos) << st.note;
  RunOptions forced;
  forced.build_id = "build-a";
  forced.force = true;
  EXPECT_EQ(StageExecutor(forced).status(f.plan.stages[0]).what, StageStatus::kRun);
}

namespace {

// A batch system in miniature: submit() only records; wait() gives each stage kind's status.
struct FakeQueue : Launcher {
  Fixture* f;
  std::vector<std::pair<std::string, std::vector<std::string>>> submitted;  // stage name, its `after`
  std::vector<std::string> events;                                          // "submit:<name>" / "wait:<id>"
  std::vector<std::string> cancelled;
  std::map<std::string, Stage> stages;
  explicit FakeQueue(Fixture* fx) : f(fx) {}
  bool asynchronous() const override { return true; }
  std::string submit(const Stage& s, const std::vector<std::string>& after) override {
    const std::string id = std::to_string(100 + submitted.size());
    submitted.push_back({s.name, after});
    events.push_back("submit:" + s.name);
    stages[id] = s;
    return id;
  }
  Outcome wait(const std::string& id) override {
    events.push_back("wait:" + stages[id].name);
    Outcome o;
    o.status = f->fake(stages[id]);
    o.seconds = 1;
    o.where = "job " + id;
    return o;
  }
  void cancel(const std::vector<std::string>& ids) override { cancelled = ids; }
};

// Runs the fixture's plan through `q`; the executor's stderr in *log.
RunResult run_queued(Fixture& f, const std::shared_ptr<FakeQueue>& q, std::string* log) {
  RunOptions o;
  o.build_id = "b";
  testing::internal::CaptureStderr();
  const RunResult r = StageExecutor(o, q).run(f.plan);
  *log = testing::internal::GetCapturedStderr();
  return r;
}

}  // namespace

TEST(StageExecutor, AnAsynchronousLauncherGetsEachStagesDependenciesAndTheReportWaitsForAll) {
  Fixture f("queue");
  auto q = std::make_shared<FakeQueue>(&f);
  std::string log;
  const RunResult r = run_queued(f, q, &log);
  EXPECT_EQ(r.status, 0) << log;
  ASSERT_EQ(q->submitted.size(), f.plan.stages.size());
  // Every dependency that was submitted is named by its job id; the report, submitted once
  // everything before it has ended (its manifest needs their timings), waits for nothing.
  for (size_t i = 0; i < f.plan.stages.size(); ++i) {
    const Stage& s = f.plan.stages[i];
    std::vector<std::string> want;
    if (!s.needs_manifest)
      for (const size_t d : s.deps) want.push_back(std::to_string(100 + d));
    EXPECT_EQ(q->submitted[i].second, want) << s.name;
  }
  const auto first_wait = std::find(q->events.begin(), q->events.end(), "wait:simulate");
  const auto report = std::find(q->events.begin(), q->events.end(), "submit:report");
  EXPECT_LT(std::distance(q->events.begin(), report), std::distance(q->events.begin(), q->events.end()) - 1);
  EXPECT_LT(first_wait, report) << "the stages before the report were not awaited first";
  EXPECT_EQ(std::find(q->events.begin(), q->events.end(), "submit:gate") < first_wait, true)
      << "the stages before the report were not all submitted at once";
  EXPECT_NE(log.find("hocc run: train    done in 1.0 s [job 102]"), std::string::npos) << log;
  for (const Stage& s : f.plan.stages) EXPECT_TRUE(fs::exists(s.done)) << s.name;
}

TEST(StageExecutor, AFailedJobCancelsTheJobsQueuedAfterIt) {
  Fixture f("queue_fail");
  f.status["train"] = 2;
  auto q = std::make_shared<FakeQueue>(&f);
  std::string log;
  const RunResult r = run_queued(f, q, &log);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.stage_failed);
  EXPECT_NE(log.find("hocc run: stage 'train' failed with exit status 2 [job 102]"), std::string::npos) << log;
  EXPECT_EQ(q->cancelled, (std::vector<std::string>{"103", "104", "105"}));  // predict, eval, gate
  for (const auto& [name, after] : q->submitted) EXPECT_NE(name, "report");
  EXPECT_FALSE(fs::exists(f.plan.stages[2].done));
}
