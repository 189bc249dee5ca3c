#include "common/paths.h"

namespace hocc::test {

const std::string& source_dir() {
  static const std::string p = HOCC_SOURCE_DIR;
  return p;
}
const std::string& reference_dir() {
  static const std::string p = HOCC_REFERENCE_DIR;
  return p;
}
const std::string& binary_dir() {
  static const std::string p = HOCC_BINARY_DIR;
  return p;
}
const std::string& hocc_exe() {
  static const std::string p = HOCC_EXE;
  return p;
}

}  // namespace hocc::test
