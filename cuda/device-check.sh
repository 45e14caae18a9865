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
# The suite holds the grid tests, the kernels against vg::Binarizer and
# vg::LaneFinder's masks, vg::SegmentFinder's frame edges and its gate
# (vg::ink_extent), vg::EllipseFinder's pockets and rings (whole and cut by
# the frame's edge), vg::match_figure's far-ring figures, vg::LineJoiner's
# whole join (CudaLineJoiner), vg::line_rule_detections (CudaLineRules),
# SegmentFinder::make_patch (CudaRingPatches) and the rings' cv::HoughLinesP on the device, the Hough
# by peaks, and the elements (vgcudabinarize,
# vglandingdetector device=cuda against device=cpu, each CUDA twin against
# its CPU element).
meson test -C "$build" --suite cuda --print-errorlogs --verbose || status=$?
# The benchmarks: CPU beside GPU, binarize at 720p, 1080p and 4K, the
# ellipse stage's small-ring search and mask rings and the segment finder's
# frame search and gate at 480p, 720p and 1080p, the whole joiner (rings' and
# whole-frame segments) and the line rules at the same sizes and the far-ring
# figures at 1080p, lanes at 540p, 720p and 1080p.
"$build/tests/bench/bench-cuda-binarize" --reps 30
"$build/tests/bench/bench-cuda-ellipses" --reps 30
"$build/tests/bench/bench-cuda-segments" --reps 30
"$build/tests/bench/bench-cuda-lines" --reps 30
"$build/tests/bench/bench-cuda-lanes" --reps 30
# The whole chain in GStreamer, device=cpu beside device=cuda, system memory
# and CUDA memory in (cudaupload), 720p, 1080p and 4K: issue 4's targets.
"$build/tests/bench/bench-cuda-pipeline" --frames 300
exit ${status:-0}
