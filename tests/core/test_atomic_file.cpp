// Whole-folder outputs: a StagingDir replaces only an empty folder or a hocc output of its kind,
// so that `--out` naming a user's folder is an error and nothing of it is deleted.
#include <gtest/gtest.h>
#include <unistd.h>

#include "common/test_util.h"
#include "core/atomic_file.h"

namespace fs = std::filesystem;
using namespace hocc;
using hocc::test::error_of;

namespace {

void make_output(const fs::path& out, const std::string& kind, const std::string& file) {
  StagingDir s(out, kind);
  write_file_atomically(s.path() / file, "x");
  s.commit();
}

}  // namespace

TEST(StagingDir, CommitLeavesTheFolderWithItsMarkerAndNoTemporary) {
  const test::TempDir r("staging");
  make_output(r.dir / "pred", "predictions", "a.txt");
  EXPECT_TRUE(fs::exists(r.dir / "pred" / "a.txt"));
  EXPECT_EQ(read_file(r.dir / "pred" / StagingDir::kMarker), "predictions\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(r.dir)) entries += e.path().filename() == "pred" ? 1 : 100;
  EXPECT_EQ(entries, 1);  // no "pred.tmp.<pid>" left
}

TEST(StagingDir, ReplacesOnlyAnEmptyFolderOrAnOutputOfItsKind) {
  const test::TempDir r("staging");
  make_output(r.dir / "pred", "predictions", "old.txt");
  make_output(r.dir / "pred", "predictions", "new.txt");  // a hocc output of the same kind: replaced
  EXPECT_FALSE(fs::exists(r.dir / "pred" / "old.txt"));
  EXPECT_TRUE(fs::exists(r.dir / "pred" / "new.txt"));
  fs::create_directories(r.dir / "empty");
  make_output(r.dir / "empty", "report", "index.html");
  EXPECT_TRUE(fs::exists(r.dir / "empty" / "index.html"));

  // A user's folder, another kind of output, a file: refused before any work, nothing deleted.
  write_file_atomically(r.dir / "mine" / "thesis.tex", "precious");
  std::string e = error_of([&] { StagingDir s(r.dir / "mine", "predictions"); });
  EXPECT_NE(e.find((r.dir / "mine").string() + ": exists and is not a hocc predictions folder (no .hocc-output"),
            std::string::npos)
      << e;
  EXPECT_EQ(read_file(r.dir / "mine" / "thesis.tex"), "precious");
  e = error_of([&] { StagingDir s(r.dir / "pred", "report"); });
  EXPECT_NE(e.find("it holds a predictions"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(r.dir / "pred" / "new.txt"));
  e = error_of([&] { StagingDir s(r.dir / "mine" / "thesis.tex", "report"); });
  EXPECT_NE(e.find("exists and is not a folder"), std::string::npos) << e;
  e = error_of([&] { StagingDir s(r.dir / "mine" / "", "report"); });  // a trailing '/' names the same folder
  EXPECT_NE(e.find("not a hocc report folder"), std::string::npos) << e;
}

TEST(StagingDir, ALongLegalNameStillHasATemporary) {
  const test::TempDir r("staging");
  const std::string name(250, 'o');
  make_output(r.dir / name, "render", "a.png");
  EXPECT_TRUE(fs::exists(r.dir / name / "a.png"));
  write_file_atomically(r.dir / name / "b.txt", "y");  // a file of the longest legal name works too
}
