// Stages as Slurm jobs (slurm.h). Each job's shell writes "<exit status> <start> <end>" (seconds
// since the epoch) to <log>.status when its stage ends, so the outcome is known even after Slurm
// has forgotten the job (MinJobAge) and without accounting (sacct needs slurmdbd).
#include "eval/experiment/slurm.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"

namespace fs = std::filesystem;

namespace hocc::experiment {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_stop(int) { g_stop = 1; }

// Runs a program found on PATH with its stdout and stderr captured; returns {status, output}.
std::pair<int, std::string> capture(const std::vector<std::string>& args) {
  int fd[2];
  if (::pipe(fd) != 0) throw std::runtime_error("pipe failed");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::dup2(fd[1], 1);
    ::dup2(fd[1], 2);
    ::close(fd[0]);
    ::close(fd[1]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    _exit(127);
  }
  ::close(fd[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    out.append(buf, size_t(n));
  }
  ::close(fd[0]);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), out};
}

std::string quote(const std::string& s) {  // for sh: one word, whatever it holds
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// The value of `key=` in scontrol's one-line record, "" when absent.
std::string field(const std::string& record, const std::string& key) {
  const std::string k = key + "=";
  size_t p = record.find(" " + k);
  if (p == std::string::npos) {
    if (record.compare(0, k.size(), k) != 0) return "";
    p = 0;
  } else {
    ++p;
  }
  const size_t b = p + k.size(), e = record.find_first_of(" \n", b);
  return record.substr(b, e == std::string::npos ? std::string::npos : e - b);
}

// The last non-empty line of a text (a tool's error, for one-line messages).
std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  return last;
}

// The last non-empty line of a job's log (its error line when the stage failed on bad input).
std::string last_line_of(const fs::path& log) { return fs::exists(log) ? last_line(read_file(log)) : ""; }

fs::path status_file(const fs::path& log) { return fs::path(log.string() + ".status"); }

}  // namespace

std::vector<std::string> sbatch_options(const std::vector<std::string>& key_values) {
  std::vector<std::string> out;
  for (const std::string& kv : key_values) {
    const std::string key = kv.substr(0, kv.find('='));
    bool ok = !key.empty();
    for (const char c : key) ok = ok && (std::islower(static_cast<unsigned char>(c)) || c == '-');
    if (!ok)
      throw InputError("--slurm-opt " + kv + ": expected key=value with a key of a-z and '-' (an sbatch option)");
    out.push_back("--" + kv);
  }
  return out;
}

SlurmLauncher::SlurmLauncher(SlurmOptions opt) : opt_(std::move(opt)) {
  const auto [rc, out] = capture({"sbatch", "--version"});
  if (rc != 0)
    throw InputError("--executor slurm: sbatch is not on PATH or cannot reach a cluster (" + last_line(out) +
                     "); install Slurm's client (Debian: slurm-client) and set SLURM_CONF when needed");
  g_stop = 0;
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
}

SlurmLauncher::~SlurmLauncher() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

std::string SlurmLauncher::submit(const Stage& g, const std::vector<std::string>& after) {
  fs::remove(status_file(g.log));
  queued_.push_back({g, after, "q" + std::to_string(ids_.size() + queued_.size())});
  return queued_.back().name;
}

const std::string& SlurmLauncher::slurm_id(const std::string& id) const {
  const auto it = ids_.find(id);
  return it == ids_.end() ? id : it->second;
}

void SlurmLauncher::flush() {
  // Groups in order of their first stage: a stage's dependencies were queued before it, so they
  // are in earlier groups (or submitted already), and submitting the groups in order resolves them.
  std::vector<std::string> keys;
  std::vector<std::vector<const Queued*>> groups;
  for (const Queued& q : queued_) {
    std::vector<std::string> after = q.after;
    std::sort(after.begin(), after.end());
    std::string key = q.stage.kind + '\n' + q.stage.cwd.string();
    for (const auto& a : after) key += "\n@" + a;
    for (const auto& o : q.stage.sbatch) key += "\n" + o;
    const auto it = std::find(keys.begin(), keys.end(), key);
    if (it == keys.end()) {
      keys.push_back(key);
      groups.push_back({&q});
    } else {
      groups[size_t(it - keys.begin())].push_back(&q);
    }
  }
  for (const auto& group : groups) {
    const std::vector<std::string> ids = submit_group(group);
    for (size_t k = 0; k < group.size(); ++k) ids_[group[k]->name] = ids[k];
  }
  queued_.clear();
}

std::vector<std::string> SlurmLauncher::submit_group(const std::vector<const Queued*>& group) {
  // One stage's shell: its threads follow the allocation (HOCC_THREADS, core/parallel.h), not the
  // node's cores; its status file is written when it ends.
  auto script_of = [&](const Stage& g) {
    const fs::path status = status_file(g.log);
    std::string script =
        "s=$(date +%s.%N); if [ -n \"${SLURM_CPUS_PER_TASK:-}\" ]; then export HOCC_THREADS=$SLURM_CPUS_PER_TASK; "
        "fi; " +
        quote(self_exe().string());
    for (const auto& a : g.args) script += " " + quote(a);
    const std::string tmp = quote(status.string() + ".tmp");
    script += "; rc=$?; e=$(date +%s.%N); printf '%s %s %s\\n' \"$rc\" \"$s\" \"$e\" > " + tmp + " && mv " + tmp + " " +
              quote(status.string()) + "; exit $rc";
    return script;
  };
  const Stage& first = group.front()->stage;
  for (const Queued* q : group) fs::create_directories(q->stage.log.parent_path());
  std::vector<std::string> args = {"sbatch", "--parsable",
                                   "--chdir=" + (first.cwd.empty() ? fs::current_path() : first.cwd).string()};
  std::string script;
  if (group.size() == 1) {
    args.insert(args.end(), {"--job-name=hocc-" + first.name, "--output=" + first.log.string()});
    script = script_of(first);
  } else {
    // Each task sends its output to its own stage's log; Slurm's own file for the task is not kept.
    args.insert(args.end(), {"--job-name=hocc-" + first.kind + "-array", "--output=/dev/null",
                             "--array=0-" + std::to_string(group.size() - 1)});
    script = "case \"$SLURM_ARRAY_TASK_ID\" in";
    for (size_t k = 0; k < group.size(); ++k)
      script += " " + std::to_string(k) + ") exec > " + quote(group[k]->stage.log.string()) + " 2>&1; " +
                script_of(group[k]->stage) + ";;";
    script += " esac";
  }
  if (!opt_.partition.empty()) args.push_back("--partition=" + opt_.partition);
  if (!group.front()->after.empty()) {
    std::string dep = "--dependency=afterok";
    for (const auto& id : group.front()->after) dep += ":" + slurm_id(id);
    args.push_back(dep);
  }
  // The experiment's resources for this stage, then the command line's options (sbatch takes the
  // last of an option given twice).
  args.insert(args.end(), first.sbatch.begin(), first.sbatch.end());
  args.insert(args.end(), opt_.sbatch.begin(), opt_.sbatch.end());
  args.insert(args.end(), {"--wrap", script});
  const auto [rc, out] = capture(args);
  // --parsable prints "id" or "id;cluster".
  const std::string printed = trimmed(out), id = printed.substr(0, printed.find(';'));
  if (rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    const std::string msg =
        "sbatch refused stage '" + first.name + "' (exit status " + std::to_string(rc) + "): " + last_line(out);
    queued_.clear();  // `group` points into it: not used after this
    cancel(submitted_);
    throw InputError(msg);
  }
  std::vector<std::string> ids;
  for (size_t k = 0; k < group.size(); ++k) {
    const Stage& g = group[k]->stage;
    ids.push_back(group.size() == 1 ? id : id + "_" + std::to_string(k));
    std::fprintf(stderr, "%s: %-8s submitted as Slurm job %s (log: %s)\n", opt_.tag.c_str(), g.name.c_str(),
                 ids.back().c_str(), g.log.c_str());
    submitted_.push_back(ids.back());
    jobs_[ids.back()] = {g.log.string(), g.name};
  }
  return ids;
}

void SlurmLauncher::draw_status(const std::string& waiting_for) const {
  std::string ids;
  for (const auto& j : submitted_) ids += (ids.empty() ? "" : ",") + j;
  const auto [rc, out] = capture({"squeue", "-h", "-r", "-o", "%T", "-j", ids});
  if (rc != 0) return;
  size_t queued = 0, running = 0;
  std::istringstream in(out);
  for (std::string st; std::getline(in, st);) {
    if (st == "PENDING") ++queued;
    else if (!trimmed(st).empty()) ++running;
  }
  const size_t ended = submitted_.size() - std::min(submitted_.size(), queued + running);
  std::fprintf(stderr, "\r\033[K%s: Slurm jobs: %zu queued, %zu running, %zu ended; waiting for %s", opt_.tag.c_str(),
               queued, running, ended, waiting_for.c_str());
  std::fflush(stderr);
}

Outcome SlurmLauncher::wait(const std::string& name_or_id) {
  flush();
  const std::string id = slurm_id(name_or_id);
  const auto& [log, name] = jobs_.at(id);
  Outcome o;
  o.where = "Slurm job " + id + ", log " + log;
  const fs::path status = status_file(log);
  const bool live = Progress::interactive();
  bool drawn = false;
  auto done = [&]() {
    if (drawn) std::fprintf(stderr, "\r\033[K");  // the stage's own line follows
    return o;
  };
  int final_polls = 0;
  for (;;) {
    if (fs::exists(status)) {
      std::istringstream in(read_file(status));
      double start = 0, end = 0;
      in >> o.status >> start >> end;
      o.seconds = end - start;
      if (o.status != 0) o.last_line = last_line_of(log);
      return done();
    }
    if (g_stop) {
      if (drawn) std::fprintf(stderr, "\n");
      drawn = false;
      std::fprintf(stderr, "%s: interrupted: cancelling %zu Slurm jobs\n", opt_.tag.c_str(), submitted_.size());
      cancel(submitted_);
      o.status = 130;
      return done();
    }
    const auto [rc, rec] = capture({"scontrol", "show", "job", "-o", id});
    const std::string state = rc == 0 ? field(rec, "JobState") : "";
    const bool over = rc != 0 || (state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" &&
                                  state != "COMPLETING" && state != "SUSPENDED" && state != "REQUEUED");
    // Ended without its status file: cancelled, timed out, killed, or its node failed. The file is
    // written just before the job ends; give a shared filesystem a few polls to show it.
    if (over && ++final_polls > 3) {
      o.status = state == "CANCELLED" ? 130 : state == "TIMEOUT" ? 124 : state == "OUT_OF_MEMORY" ? 137 : 1;
      o.where += ", " + (state.empty() ? std::string("no longer known to Slurm") : state);
      o.last_line = last_line_of(log);
      return done();
    }
    if (live && !over) {
      draw_status(name);
      drawn = true;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(over ? 0.5 : opt_.poll_seconds));
  }
}

void SlurmLauncher::cancel(const std::vector<std::string>& ids) {
  queued_.clear();  // what was not submitted is not submitted now
  std::vector<std::string> args = {"scancel"};
  for (const auto& id : ids)
    if (ids_.count(id) || jobs_.count(id)) args.push_back(slurm_id(id));
  if (args.size() == 1) return;
  capture(args);  // jobs that have ended are not an error worth reporting
}

}  // namespace hocc::experiment
