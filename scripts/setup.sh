#!/usr/bin/env bash
# Installs every Debian package hocc needs on a Debian 12 machine, as root, non-interactively.
# Idempotent: packages already present are skipped, and apt is not touched when nothing is missing.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build ccache pkg-config git
  # core: linear algebra, camera models and images, configs, JSON, CLI, zip members of .npz
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libzip-dev zipcmp zipmerge ziptool zlib1g-dev
  # simulator ray casting; point clouds (PCD IO, voxel filters)
  libembree-dev libpcl-dev
  # motion alignment of odometry poses (point-to-plane ICP; its registration pipelines only)
  libopen3d-dev
  # networks (CPU libtorch) and a fast BLAS for it (platform.md: reference BLAS is ~30x slower)
  libtorch-dev libopenblas0-pthread
  # off-screen rendering, animations; .vti export with VTK's XML writer (also pulled in by libpcl-dev)
  libosmesa6-dev libwebp-dev libvtk9-dev
  # tests and benchmarks; numpy to check that written files read back in numpy; PyTorch to export
  # the TorchScript module that `hocc predict --torchscript` is tested with (~30 s to install);
  # clang-format for the layout check of .clang-format
  libgtest-dev libgmock-dev libbenchmark-dev python3-numpy python3-torch clang-format
  # the HTML report is checked in headless Chromium
  chromium
  # scale-out: hocc run --executor slurm, tested on a single-node cluster the tests start
  slurm-wlm munge
)

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then exec sudo -E bash "$0" "$@"; fi
  echo "setup.sh: must run as root (apt-get install)" >&2
  exit 2
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
