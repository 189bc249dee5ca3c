// Running a plan (experiment.h): the stages in order, each skipped when its cached output is
// complete (its `.done` marker exists) and was made by this build.
//
// An Executor runs a whole plan. StageExecutor keeps the contract below and hands each stage to a
// Launcher: by default a child process of this same executable, one after the other; on a cluster
// a Slurm job (slurm.h), submitted with its dependencies so that independent stages run at once.
// Stages are self-contained (args, cwd, out, done, log, deps). The contract:
//  - a stage whose marker exists is reused when the marker's build is this one (or with
//    reuse_stale), else run again; `force` runs every stage;
//  - before a stage runs, its old output folder is removed (unless keep_output; a file output is
//    replaced atomically by the stage itself, so a failed re-run keeps it) and, for the report,
//    the manifest is written; after it succeeds, its marker records the build and seconds;
//  - a stage with `resume_from` (train) that was interrupted is continued, not restarted: when that
//    file exists in its output and started_marker(stage) names this build (or with reuse_stale),
//    the output is kept and `resume_args` are appended; otherwise the marker is written (build)
//    before the stage starts from scratch;
//  - a failed stage ends the chain with its exit status; a gate's exit 1 (a regression) does not:
//    the stages after it still run and the run's status is 1.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eval/experiment/experiment.h"

namespace hocc::experiment {

/// How a run of a plan ended.
struct RunResult {
  int status = 0;             ///< exit status for `hocc run`: 0; 1 when the gate failed; else the failed stage's
  bool stage_failed = false;  ///< a stage failed and ended the chain (status is its exit status)
  bool gate_failed = false;
  std::filesystem::path output;  ///< absolute: the last stage's index.html when it has one, else its output
};

/// The marker a resumable stage's output gets when it starts: JSON {stage, build[, seconds]}, where
/// seconds add up the sittings that ended unfinished (the `.done` marker then holds the total).
inline std::filesystem::path started_marker(const Stage& s) { return s.out / ".started"; }

class Executor {
 public:
  virtual ~Executor() = default;
  /// Runs plan.stages in order (see the contract above). Bad input (no stage could run) throws
  /// InputError; a failed stage is a RunResult, not an exception.
  virtual RunResult run(const Plan& plan) = 0;
};

/// How a stage that ran ended.
struct Outcome {
  int status = 0;         ///< its exit status (128 + signal when killed; 130 when cancelled)
  double seconds = 0;     ///< how long it ran
  std::string where;      ///< for messages: "" here, "Slurm job 12, log ..." on a cluster
  std::string last_line;  ///< on failure, the last line of its log when its output went to one
};

/// Where stages run. The executor decides what runs and keeps the cache; a launcher starts a
/// stage and reports how it ended. A synchronous launcher (this machine) runs the stage inside
/// submit(); an asynchronous one (a batch system) returns at once and lets the stage wait for
/// the jobs named in `after` to succeed.
class Launcher {
 public:
  virtual ~Launcher() = default;
  virtual bool asynchronous() const = 0;
  /// Starts `stage` (args with resume arguments added, if any) after the stages whose ids are
  /// `after` succeed; returns its id.
  virtual std::string submit(const Stage& stage, const std::vector<std::string>& after) = 0;
  /// Waits for a submitted stage to end.
  virtual Outcome wait(const std::string& id) = 0;
  /// Stops submitted stages that have not ended (after a failure or Ctrl-C).
  virtual void cancel(const std::vector<std::string>& ids) = 0;
};

struct RunOptions {
  bool force = false;        ///< run every stage, cached or not (--force)
  bool reuse_stale = false;  ///< reuse stages made by another build (--reuse-stale-cache)
  /// Identity recorded in markers and compared with theirs; empty: build_id() (computed on first need).
  std::string build_id;
  /// Whether a subcommand is part of this build; the chain stops before the first that is not.
  /// Empty: every subcommand is.
  std::function<bool(const std::string& kind)> available;
  /// What the progress and error lines on stderr start with ("hocc run: train done in ...").
  std::string tag = "hocc run";
  /// Runs one stage here and returns its exit status. Empty: run_child(stage.args, stage.cwd).
  /// Used when no launcher is given.
  std::function<int(const Stage& stage)> launch;
};

/// What StageExecutor::run would do with a stage now (`hocc run --plan` shows it).
struct StageStatus {
  enum What { kCached, kRun, kResume } what = kRun;
  /// Why a stage with an earlier output runs anyway ("made by another hocc build: ..."), or "".
  std::string note;
  double seconds = -1;  ///< kCached: how long it took when it ran (-1: its marker does not say)
};

/// Runs the plan's stages that are not cached with a launcher (default: child processes here, one
/// at a time), printing one line per stage on stderr ("hocc run: ...") and writing
/// OUT_DIR/timings.json ({stage name: {seconds, output, hash[, cached]}}) as it goes.
class StageExecutor : public Executor {
 public:
  explicit StageExecutor(RunOptions opt = {}, std::shared_ptr<Launcher> launcher = nullptr);
  RunResult run(const Plan& plan) override;
  /// What run() would do with `stage` (the cache and resume rules above); reads, writes nothing.
  StageStatus status(const Stage& stage);

 private:
  const std::string& build();
  RunOptions opt_;
  std::shared_ptr<Launcher> launcher_;
};

/// This executable (/proc/self/exe; when it was rebuilt during the run, the new file).
std::filesystem::path self_exe();

/// Identity of this build: 64-bit FNV-1a over the executable's bytes (8 at a time), 16 hex digits.
/// Computed once per process (about 0.2 s). Stage markers record it, so that a stage made by
/// other code is not reused.
const std::string& build_id();

/// Runs `self_exe() args...` in folder `cwd` (empty: this process's) with this process's stdout
/// and stderr, and waits; returns its exit status (128 + signal when it was killed).
int run_child(const std::vector<std::string>& args, const std::filesystem::path& cwd);

}  // namespace hocc::experiment
