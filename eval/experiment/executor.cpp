// The local executor (executor.h): stages as child processes of this executable, in order.
#include "eval/experiment/executor.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <iomanip>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/dir_lock.h"
#include "core/error.h"
#include "eval/experiment/manifest.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace hocc::experiment {

fs::path self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the hocc executable (/proc/self/exe)");
  // Rebuilt while this run goes on: the kernel marks the old file deleted; run the new one.
  const std::string s = p.string(), del = " (deleted)";
  if (s.size() > del.size() && s.compare(s.size() - del.size(), del.size(), del) == 0)
    p = s.substr(0, s.size() - del.size());
  return p;
}

const std::string& build_id() {
  static const std::string id = [] {
    std::ifstream f(self_exe(), std::ios::binary);
    if (!f) throw std::runtime_error("cannot read the hocc executable to identify the build");
    uint64_t h = 1469598103934665603ull;
    std::vector<char> buf(size_t(1) << 20);
    while (f) {
      f.read(buf.data(), std::streamsize(buf.size()));
      const size_t n = size_t(f.gcount());
      size_t i = 0;
      for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, buf.data() + i, 8);
        h = (h ^ w) * 1099511628211ull;
      }
      for (; i < n; ++i) h = (h ^ uint8_t(buf[i])) * 1099511628211ull;
    }
    std::ostringstream o;
    o << std::hex << std::setw(16) << std::setfill('0') << h;
    return o.str();
  }();
  return id;
}

int run_child(const std::vector<std::string>& args, const fs::path& cwd) {
  std::vector<char*> argv;
  const std::string exe = self_exe().string();
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The child inherits the buffers: what is pending here would be printed twice.
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) _exit(127);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

namespace {

// Child processes here, one at a time: the stage has ended when submit() returns.
class ChildLauncher : public Launcher {
 public:
  explicit ChildLauncher(std::function<int(const Stage&)> launch) : launch_(std::move(launch)) {}
  bool asynchronous() const override { return false; }
  std::string submit(const Stage& g, const std::vector<std::string>&) override {
    const auto t0 = std::chrono::steady_clock::now();
    Outcome o;
    o.status = launch_ ? launch_(g) : run_child(g.args, g.cwd);
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ended_.push_back(o);
    return std::to_string(ended_.size() - 1);
  }
  Outcome wait(const std::string& id) override { return ended_.at(std::stoul(id)); }
  void cancel(const std::vector<std::string>&) override {}

 private:
  std::function<int(const Stage&)> launch_;
  std::vector<Outcome> ended_;
};

}  // namespace

StageExecutor::StageExecutor(RunOptions opt, std::shared_ptr<Launcher> launcher)
    : opt_(std::move(opt)), launcher_(std::move(launcher)) {
  if (!launcher_) launcher_ = std::make_shared<ChildLauncher>(opt_.launch);
}

const std::string& StageExecutor::build() {
  if (opt_.build_id.empty()) opt_.build_id = build_id();
  return opt_.build_id;
}

StageStatus StageExecutor::status(const Stage& g) {
  StageStatus st;
  if (opt_.force) return st;
  const bool marked = fs::exists(g.done);
  const json done = marked ? read_json_or_null(g.done) : json();
  const bool same_build = done.is_object() && done.value("build", "") == build();
  if (marked && (same_build || opt_.reuse_stale)) {
    st.what = StageStatus::kCached;
    if (done.is_object() && done.contains("seconds") && done["seconds"].is_number())
      st.seconds = done["seconds"].get<double>();
    return st;
  }
  if (marked) st.note = "made by another hocc build: running it again (--reuse-stale-cache keeps it)";
  if (g.resume_from.empty() || !fs::exists(g.resume_from)) return st;
  // Continuing another build's half-run would mix two builds' code in one model.
  const json started = read_json_or_null(started_marker(g));
  if ((started.is_object() && started.value("build", "") == build()) || opt_.reuse_stale) {
    st.what = StageStatus::kResume;
    st.note.clear();
  } else {
    st.note = "was interrupted in another hocc build: starting it over (--reuse-stale-cache continues it)";
  }
  return st;
}

RunResult StageExecutor::run(const Plan& plan) {
  // One run per out dir at a time: a second would run every stage again over the first's outputs.
  const DirLock lock(plan.out_dir, opt_.tag + ", pid " + std::to_string(::getpid()));
  if (const size_t n = remove_stale_temporaries(plan.out_dir))
    std::fprintf(stderr, "%s: removed %zu temporaries of killed runs\n", opt_.tag.c_str(), n);
  for (const PlannedFile& f : plan.files)
    if (!fs::exists(f.path) || read_file(f.path) != f.text) write_file_atomically(f.path, f.text);
  RunResult res;
  json timings = json::object();
  // The output of the last stage in plan order that is cached or has succeeded.
  std::optional<size_t> reached;
  auto reach = [&](size_t i) { reached = std::max(reached.value_or(i), i); };
  const fs::path timings_file = plan.out_dir / "timings.json";
  std::vector<std::string> job(plan.stages.size());  // id of each submitted stage, "" otherwise
  std::deque<size_t> pending;                        // submitted, not yet waited for, in plan order

  // Waits for the pending stages in plan order; false when one failed (the rest are cancelled).
  auto settle = [&]() {
    while (!pending.empty()) {
      const size_t i = pending.front();
      pending.pop_front();
      const Stage& g = plan.stages[i];
      const Outcome o = launcher_->wait(job[i]);
      const std::string where = o.where.empty() ? "" : " [" + o.where + "]";
      if (g.exit1_is_verdict && o.status == 1) {
        // A regression, not an error: no marker (the gate runs again next time), the report still
        // shows it.
        std::fprintf(stderr, "%s: gate     FAILED in %.1f s (%s)%s\n", opt_.tag.c_str(), o.seconds, g.out.c_str(),
                     where.c_str());
        res.gate_failed = true;
        reach(i);
        continue;
      }
      // A resumable stage's sittings add up: the .started marker keeps the seconds of those before.
      json started = g.resume_from.empty() ? json() : read_json_or_null(started_marker(g));
      const double before = started.is_object() && started.contains("seconds") && started["seconds"].is_number()
                                ? started["seconds"].get<double>()
                                : 0.0;
      if (o.status != 0) {
        if (started.is_object()) {
          started["seconds"] = before + o.seconds;
          write_file_atomically(started_marker(g), started.dump() + "\n");
        }
        std::fprintf(stderr, "%s: stage '%s' failed with exit status %d%s\n", opt_.tag.c_str(), g.name.c_str(),
                     o.status, where.c_str());
        if (!o.last_line.empty()) std::fprintf(stderr, "%s: its log ends: %s\n", opt_.tag.c_str(), o.last_line.c_str());
        res.status = o.status;
        res.stage_failed = true;
        std::vector<std::string> rest;
        for (const size_t k : pending) rest.push_back(job[k]);
        launcher_->cancel(rest);
        pending.clear();
        return false;
      }
      const double seconds = before + o.seconds;
      timings[g.name] = {{"seconds", seconds}, {"output", g.out.string()}, {"hash", g.hash}};
      write_file_atomically(g.done, json({{"stage", g.name}, {"seconds", seconds}, {"build", build()}}).dump() + "\n");
      write_file_atomically(timings_file, timings.dump(1) + "\n");  // read by the report stage
      std::fprintf(stderr, "%s: %-8s done in %.1f s%s\n", opt_.tag.c_str(), g.name.c_str(), o.seconds, where.c_str());
      reach(i);
    }
    return true;
  };

  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const Stage& g = plan.stages[i];
    if (opt_.available && !opt_.available(g.kind)) {
      if (!settle()) return res;
      std::fprintf(stderr, "%s: stage '%s' is not part of this build; stopping after the stages before it\n",
                   opt_.tag.c_str(), g.name.c_str());
      break;
    }
    const StageStatus st = status(g);
    if (!st.note.empty()) std::fprintf(stderr, "%s: %-8s %s\n", opt_.tag.c_str(), g.name.c_str(), st.note.c_str());
    if (st.what == StageStatus::kCached) {
      std::fprintf(stderr, "%s: %-8s cached (%s)\n", opt_.tag.c_str(), g.name.c_str(), g.out.c_str());
      // The time it took when it ran (the marker keeps it), so the report's timings stay whole.
      if (st.seconds >= 0)
        timings[g.name] = {{"seconds", st.seconds}, {"output", g.out.string()}, {"hash", g.hash}, {"cached", true}};
      reach(i);
      continue;
    }
    // The report reads the manifest, which needs every stage before it settled.
    if (g.needs_manifest && !settle()) return res;
    const bool resume = st.what == StageStatus::kResume;
    Stage launched = g;
    if (resume) launched.args.insert(launched.args.end(), g.resume_args.begin(), g.resume_args.end());
    std::fprintf(stderr, "%s: %-8s %s: hocc", opt_.tag.c_str(), g.name.c_str(), resume ? "resuming" : "running");
    for (const auto& a : launched.args) std::fprintf(stderr, " %s", a.c_str());
    std::fprintf(stderr, "\n");
    // A folder output is cleared first (a stage that fails half-way must not leave a mix); a file
    // output is replaced atomically by its command, so a failed re-run keeps the old one.
    if (!resume && !g.keep_output && fs::is_directory(g.out)) fs::remove_all(g.out);
    fs::remove(g.done);  // until it succeeds again: a forced re-run that fails is not a cache
    if (!resume && !g.resume_from.empty()) {
      fs::create_directories(g.out);
      write_file_atomically(started_marker(g), json({{"stage", g.name}, {"build", build()}}).dump() + "\n");
    }
    if (g.needs_manifest) write_manifest(plan, timings);
    std::vector<std::string> after;
    for (const size_t d : g.deps)
      if (!job[d].empty() && std::find(pending.begin(), pending.end(), d) != pending.end()) after.push_back(job[d]);
    job[i] = launcher_->submit(launched, after);
    pending.push_back(i);
    if (!launcher_->asynchronous() && !settle()) return res;
  }
  if (!settle()) return res;
  write_file_atomically(timings_file, timings.dump(1) + "\n");
  if (!reached) throw InputError(plan.experiment + ": no stage could run in this build");
  const fs::path& last_output = plan.stages[*reached].out;
  const fs::path index = last_output / "index.html";
  res.output = fs::absolute(fs::exists(index) ? index : last_output);
  if (res.gate_failed) res.status = 1;
  return res;
}

}  // namespace hocc::experiment
