#!/bin/sh
# The CUDA device check (issue 4): configure with CUDA required, build, run
# the cuda test suite, on a machine with an NVIDIA GPU and nvcc. Run from the
# repository root: sh cuda/device-check.sh [build-dir]. A few minutes.
set -eu
build=${1:-build-device}
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv || echo "nvidia-smi: not found or no GPU"
/usr/local/cuda/bin/nvcc --version | tail -1 || true
if [ -d "$build" ]; then
  meson configure "$build" -Dcuda=enabled
else
  meson setup "$build" -Dcuda=enabled
fi
ninja -C "$build"
# --verbose: a skip ("no CUDA device: skipped") shows here, so a run that checked nothing is plain.
meson test -C "$build" --suite cuda --print-errorlogs --verbose
