// A real single-node Slurm cluster on this machine for one test, started and stopped with
// scripts/local_slurm.sh (munged, slurmctld and slurmd with their state in a temporary folder, on
// free ports). SLURM_CONF is set for this process and the commands it runs.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/cli_util.h"
#include "common/paths.h"

namespace hocc::test {

class LocalSlurm {
 public:
  LocalSlurm() : dir_(temp_dir("slurm")) {
    const CliResult r = sh("bash " + script() + " start " + dir_.string() + " 2>&1");
    if (r.status != 0) {
      error_ = "local_slurm.sh start: exit status " + std::to_string(r.status) + ": " + r.output;
      return;
    }
    ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
    up_ = true;
  }
  ~LocalSlurm() {
    sh("bash " + script() + " stop " + dir_.string() + " 2>&1");
    ::unsetenv("SLURM_CONF");
  }
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;

  bool up() const { return up_; }
  const std::string& error() const { return error_; }  ///< why it did not start

 private:
  static std::string script() { return hocc::test::source_dir() + "/scripts/local_slurm.sh"; }
  std::filesystem::path dir_;
  bool up_ = false;
  std::string error_;
};

}  // namespace hocc::test
