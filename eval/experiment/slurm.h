// Stages as Slurm jobs (docs/SCALE_OUT.md): a Launcher (executor.h) that submits each stage with
// sbatch, chained by --dependency=afterok on the jobs of the stages it needs, so that stages which
// do not need each other (the models of an experiment) run at once. Stages of one kind that need
// the same jobs and get the same resources (the trainings of an experiment's models, the shards of
// one evaluation) become one job array, one task per stage. Slurm schedules; hocc submits, follows
// the jobs with scontrol and cancels them with scancel. The cache, markers and timings stay the
// executor's, so a run here and a run on the cluster share one out dir.
//
// The jobs run this same hocc executable in the stage's working folder: the cluster must see the
// same filesystem paths (a shared filesystem), as Slurm's own batch jobs do.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "eval/experiment/executor.h"

namespace hocc::experiment {

struct SlurmOptions {
  std::string partition;            ///< sbatch --partition; empty: the cluster's default
  std::vector<std::string> sbatch;  ///< extra sbatch options, each "--key=value" (from --slurm-opt key=value)
  double poll_seconds = 2;          ///< how often scontrol is asked about a running job
  std::string tag = "hocc run";     ///< what its lines on stderr start with
};

/// Parses --slurm-opt values: "key=value" (or "key") become "--key=value"; a key that is not
/// [a-z-]+ throws InputError naming the option.
std::vector<std::string> sbatch_options(const std::vector<std::string>& key_values);

class SlurmLauncher : public Launcher {
 public:
  /// Checks that sbatch is on PATH (InputError when not).
  explicit SlurmLauncher(SlurmOptions opt);
  ~SlurmLauncher() override;
  bool asynchronous() const override { return true; }
  /// Queues the stage and returns a name for it ("q<N>"); the queued stages are submitted together
  /// at the first wait() or cancel(), so that those of one kind with the same `after` and
  /// resources go as one array. A stage alone: sbatch --parsable --job-name=hocc-<stage>
  /// --output=<stage log> --chdir=<cwd> [--dependency=afterok:<ids>] ... --wrap "<hocc> <args>";
  /// several: --array=0-<n-1> --job-name=hocc-<kind>-array, each task writing its stage's log.
  std::string submit(const Stage& stage, const std::vector<std::string>& after) override;
  /// Polls `scontrol show job -o` until the job (or array task) is in a final state, with a live
  /// count of the jobs on a terminal (not in CI logs). Ctrl-C (SIGINT) or SIGTERM
  /// while waiting cancels every job this launcher submitted and returns status 130.
  Outcome wait(const std::string& id) override;
  /// scancel for the named stages that were submitted. Every stage still queued (not yet given to
  /// sbatch) is dropped too, named or not: the executor cancels only when the run ends (a failed
  /// stage or Ctrl-C), so nothing queued would ever be waited for.
  void cancel(const std::vector<std::string>& ids) override;

 private:
  struct Queued {
    Stage stage;
    std::vector<std::string> after;  // names returned by submit()
    std::string name;                // "q<N>"
  };
  /// Submits the queued stages, grouped into arrays; maps each name to its Slurm id ("12" or "12_3").
  void flush();
  /// Submits one job (one stage) or one array (several); returns the Slurm id of each stage.
  std::vector<std::string> submit_group(const std::vector<const Queued*>& group);
  /// The Slurm id behind a name from submit() (after flush()), or `id` itself.
  const std::string& slurm_id(const std::string& id) const;
  /// On a terminal: "Slurm jobs: N queued, M running, K ended; waiting for <stage>", redrawn.
  void draw_status(const std::string& waiting_for) const;
  SlurmOptions opt_;
  struct Job {
    std::string log, name;  // for messages
  };
  std::vector<Queued> queued_;              // submitted to this launcher, not yet to Slurm
  std::map<std::string, std::string> ids_;  // name from submit() -> Slurm id
  std::vector<std::string> submitted_;      // Slurm ids (array tasks as "12_3"), in submission order
  std::map<std::string, Job> jobs_;         // by Slurm id
};

}  // namespace hocc::experiment
