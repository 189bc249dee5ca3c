// The out-dir lock of `hocc run` and the sweep of temporaries left by killed processes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/dir_lock.h"

namespace fs = std::filesystem;
using namespace hocc;
using hocc::test::error_of;

namespace {}  // namespace

TEST(DirLock, ASecondHolderIsRefusedWithTheFirstsDescription) {
  const test::TempDir r("lock");
  {
    const DirLock first(r.dir / "out", "hocc run --config a.yaml, pid 1");
    const std::string e = error_of([&] { DirLock second(r.dir / "out", "second"); });
    EXPECT_NE(e.find((r.dir / "out").string() + ": in use by hocc run --config a.yaml, pid 1"), std::string::npos) << e;
  }
  EXPECT_NO_THROW(DirLock(r.dir / "out", "third"));  // released with its holder
}

TEST(DirLock, AKilledHolderReleasesTheLock) {
  const test::TempDir r("lock");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const DirLock lock(r.dir, "child");
    const char c = 'x';
    if (::write(fds[1], &c, 1) != 1) _exit(1);
    ::pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(fds[0], &c, 1), 1);
  EXPECT_NE(error_of([&] { DirLock l(r.dir, "parent"); }).find("in use by child"), std::string::npos);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_NO_THROW(DirLock(r.dir, "parent"));
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(StaleTemporaries, OnlyThoseOfDeadProcessesAreRemoved) {
  const test::TempDir r("lock");
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) _exit(0);
  int status = 0;
  ::waitpid(dead, &status, 0);
  const std::string d = std::to_string(dead), me = std::to_string(::getpid());
  write_file_atomically(r.dir / "a" / "b" / ("labels.npz.tmp." + d), "x");
  write_file_atomically(r.dir / ("data.tmp." + d) / "clip" / "f.png", "x");  // a staged folder
  write_file_atomically(r.dir / ("result.json.tmp." + me), "mine");          // this process is alive
  write_file_atomically(r.dir / "notes.tmp.txt", "not a temporary");
  EXPECT_EQ(remove_stale_temporaries(r.dir), 2u);
  EXPECT_FALSE(fs::exists(r.dir / "a" / "b" / ("labels.npz.tmp." + d)));
  EXPECT_FALSE(fs::exists(r.dir / ("data.tmp." + d)));
  EXPECT_TRUE(fs::exists(r.dir / ("result.json.tmp." + me)));
  EXPECT_TRUE(fs::exists(r.dir / "notes.tmp.txt"));
  EXPECT_TRUE(fs::exists(r.dir / "a" / "b"));
}
