// Program start-up settings shared by every hocc binary.
#pragma once

namespace hocc {

/// Sets glibc malloc so that large buffers are not mmap'ed and unmapped on every allocation
/// (M_MMAP_THRESHOLD and M_TRIM_THRESHOLD at 1 GiB: 3-12x faster tensor code on this platform),
/// and, in binaries linking libtorch, the torch thread count to the number of cores
/// (libtorch defaults to 1 here). Call once, first thing in main().
void init_runtime();

/// Hook that the torch-using library installs (models/) so that init_runtime() sets the thread
/// count without core depending on torch.
using RuntimeHook = void (*)();
void set_torch_runtime_hook(RuntimeHook hook);

}  // namespace hocc
