// GridSpec::from_range (core/grid.h): a range that is no finite whole number of voxels is an
// InputError naming where it came from, before any arithmetic on it (an infinite bound, found by
// libFuzzer, was cast to an integer: undefined behaviour), and so is a range of too many voxels.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/test_util.h"
#include "core/error.h"
#include "core/grid.h"

namespace hocc {
namespace {

TEST(Grid, ARangeThatIsNotAFiniteWholeNumberOfVoxelsIsAnInputError) {
  const GridSpec ok = GridSpec::from_range({-10, -10, -1.5}, {10, 10, 0.9}, 0.1, "g.yaml: grid");
  EXPECT_EQ(ok.dims[0], 200);
  EXPECT_EQ(ok.dims[2], 24);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (const Eigen::Vector3d& lo : {Eigen::Vector3d(-inf, -10, -1.5), Eigen::Vector3d(nan, -10, -1.5),
                                    Eigen::Vector3d(-10, -10, 0.9), Eigen::Vector3d(-10.05, -10, -1.5)}) {
    const std::string e = test::error_of([&] { GridSpec::from_range(lo, {10, 10, 0.9}, 0.1, "g.yaml: grid"); });
    EXPECT_NE(e.find("g.yaml: grid"), std::string::npos) << e;
    EXPECT_NE(e.find("is not a positive whole number"), std::string::npos) << e;
  }
  EXPECT_THROW(GridSpec::from_range({-10, -10, -1.5}, {inf, 10, 0.9}, 0.1, "g"), InputError);
}

// A finite range of more voxels than an int64 holds (libFuzzer: its count was cast to one for the
// message, undefined behaviour) and an ordinary too-large one, each named with its count.
TEST(Grid, TooManyVoxelsAlongAnAxisIsAnInputErrorWithItsCount) {
  std::string e = test::error_of([] {
    GridSpec::from_range({-10, -1.6e25, -1.5}, {10, 10, 0.9}, 0.1, "d.yaml: grid");
  });
  EXPECT_NE(e.find("d.yaml: grid: 1.6e+26 voxels along axis y"), std::string::npos) << e;
  e = test::error_of([] { GridSpec::from_range({-10, -10, -1.5}, {10, 10, 0.9}, 0.001, "d.yaml: grid"); });
  EXPECT_NE(e.find("d.yaml: grid: 20000 voxels along axis x"), std::string::npos) << e;
}

}  // namespace
}  // namespace hocc
