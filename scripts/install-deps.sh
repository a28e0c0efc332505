#!/usr/bin/env bash
# Installs every Debian package hullgraph needs. Idempotent: skips apt entirely
# when everything is already present, so the README commands stay fast on re-runs.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config python3
  libeigen3-dev nlohmann-json3-dev libcli11-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # Vulkan: loader, headers, lavapipe (mesa), validation layers, GLSL compiler
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools vulkan-tools
  # OpenCL: ICD loader, headers, PoCL CPU driver
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo
  # Synthetic workcell: Embree ray casting; OpenCV for calibration YAML, images and video;
  # opencv-doc for the sample calibration files and videos users already know
  libembree-dev libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-videoio-dev libopencv-video-dev opencv-doc
  # the segmentation peers CNT and GSOC (opencv_contrib's bgsegm)
  libopencv-contrib-dev
  # OctoMap .bt export of the reconstruction, and its tools to read it back
  liboctomap-dev octomap-tools
  # FCL, the distance queries' peer in `hullgraph distance` and the benchmarks
  libfcl-dev
  # OMPL: the blackboard's PRM and RRT-Connect agents
  libompl-dev
  # Camera nodes on their own machines: ZeroMQ (C library and the C++ header binding) and the
  # two codecs the transport measures (zstd, the default, and LZ4)
  libzmq3-dev cppzmq-dev libzstd-dev liblz4-dev
  # libFuzzer (clang's runtime) for the fuzz targets' smoke run; util-linux's flock for tests
  clang libclang-rt-14-dev util-linux
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "installing: ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
