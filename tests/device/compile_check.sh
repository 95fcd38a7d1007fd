#!/usr/bin/env bash
# Compiles tests/device/kernels_device.cu with nvcc (device code for every kernel, as double).
# Exit 77 (ctest: skipped) with a message when nvcc is not installed.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
nvcc=$(command -v nvcc || true)
[ -z "$nvcc" ] && [ -x /usr/local/cuda/bin/nvcc ] && nvcc=/usr/local/cuda/bin/nvcc
if [ -z "$nvcc" ]; then
  echo "SKIPPED: nvcc not found (PATH or /usr/local/cuda/bin); the device-compile check needs CUDA"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$nvcc" --version | tail -n 2
"$nvcc" -std=c++20 -I"$root" -Werror all-warnings -c "$root/tests/device/kernels_device.cu" -o "$out/kernels_device.o"
echo "device compile OK: every kernel instantiated for double in __global__ functions"
