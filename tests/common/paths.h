// Where the tests and benchmarks find the source tree, the reference data, the build tree and the
// built `hocc` binary: absolute paths fixed when the build is configured.
// They are compiled into one source of their own (paths.cpp) rather than given to every test source
// as definitions, so that the other sources compile to the same objects in any checkout and a
// clone elsewhere is served from the compiler cache.
#pragma once

#include <string>

namespace hocc::test {

/// The source tree (configs/, scripts/, tests/), absolute.
const std::string& source_dir();
/// The metric reference data (tests/data/reference), absolute.
const std::string& reference_dir();
/// The build tree, absolute.
const std::string& binary_dir();
/// The built `hocc` binary, absolute; a test that runs it is declared RUNS_CLI so that it is built.
const std::string& hocc_exe();

}  // namespace hocc::test
