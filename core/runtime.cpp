#include "core/runtime.h"

#include <malloc.h>

namespace hocc {

namespace {
RuntimeHook& torch_hook() {
  static RuntimeHook hook = nullptr;
  return hook;
}
}  // namespace

void set_torch_runtime_hook(RuntimeHook hook) { torch_hook() = hook; }

void init_runtime() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  if (torch_hook()) torch_hook()();
}

}  // namespace hocc
