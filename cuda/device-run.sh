#!/bin/sh
# The device check on a GPU machine (issue 4), from the bundle that
# cuda/device-bundle.sh made here and the device tool carries (.device/):
# no build there, and none of GStreamer, OpenCV or GoogleTest needed there.
# Runs every CUDA device test, the CUDA element tests and every CUDA
# benchmark (CPU beside GPU, in the same run), each under a time limit; a
# failing step does not stop the others. Everything goes to one log,
# $OUT/device-run.log (the device tool brings back at most 8 files), and the
# summary to $OUT/summary.txt; it exits non-zero when a step failed.
#   sh cuda/device-run.sh            (from the repository root)
# A few minutes on an H100: the tests about a minute, the benchmarks the rest.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
out=${OUT:-/tmp/vguide-device-out}
mkdir -p "$out"
log="$out/device-run.log"
: > "$log"
dir=/tmp/vguide-device
rm -rf "$dir"
mkdir -p "$dir"
bundle="$root/.device/bundle.tar.xz"
if [ ! -f "$bundle" ]; then
  echo "no bundle: run sh cuda/device-bundle.sh on the build machine and carry .device" | tee -a "$log"
  exit 2
fi
# The bundle was built against glibc 2.36 (Debian 12): an older one cannot load it.
glibc=$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')
case "$glibc" in
  2.[0-9]|2.[0-2][0-9]|2.3[0-5]) echo "glibc $glibc here: the bundle needs 2.36 or later" | tee -a "$log"; exit 2 ;;
esac
if command -v xz >/dev/null 2>&1; then
  tar -C "$dir" -xJf "$bundle" || { echo "the bundle did not unpack" | tee -a "$log"; exit 2; }
else  # no xz on the machine: Python's
  python3 -c 'import sys, tarfile; tarfile.open(sys.argv[1]).extractall(sys.argv[2])' "$bundle" "$dir" ||
    { echo "the bundle did not unpack" | tee -a "$log"; exit 2; }
fi
# The bundle's libraries for its programs alone (the shell's tools keep the machine's).
step_env="LD_LIBRARY_PATH=$dir/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export GST_PLUGIN_SYSTEM_PATH="$dir/gst" GST_PLUGIN_PATH="$dir/gst" GST_REGISTRY="$dir/registry.bin"
[ -x "$dir/bin/gst-plugin-scanner" ] && export GST_PLUGIN_SCANNER="$dir/bin/gst-plugin-scanner"
# The shared media do not travel: the tests that read them skip, saying so.
# The bundled media do (the tests find them here, not where they were built).
export VGUIDE_SHARED_MEDIA="$root/../shared/media" VGUIDE_SOURCE_ROOT="$root"
. "$root/cuda/device-steps.sh"
# Everything within 9 minutes: the device tool gives a call 10.
deadline=$(( $(date +%s) + 540 ))

{
  echo "bundle of commit $(cat "$root/.device/commit" 2>/dev/null || echo unknown)"
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv 2>&1 || echo "nvidia-smi: none"
  uname -a
} | tee -a "$log"
# The tests: each kernel's answers against the CPU's on the device, the
# elements (each CUDA twin against its CPU element, device=cuda against
# device=cpu, pipelined, tracked, CUDA memory in) and the device memories.
for t in "$dir"/bin/test_cuda_*_device; do
  step "$(basename "$t")" 90 "$t"
done
step test_elements_cuda 240 "$dir/bin/test_elements_cuda"
step test_device_memory 60 "$dir/bin/test_device_memory"
# The bundled CUDA config on the bundled clip, tracked: its summary's frame
# rate, frames with a detection, and GPU waits and allocations.
step vguide-landing-cuda 60 "$dir/bin/vguide" run "$root/configs/landing-cuda.yaml" \
  --var input="$root/media/clips/landing-triangles.mp4" --var output="$dir/landing-cuda.jsonl"
# The benchmarks: per kernel and end to end, CPU beside GPU in one run.
step bench-cuda-binarize 90 "$dir/bin/bench-cuda-binarize" --reps 30
step bench-cuda-ellipses 90 "$dir/bin/bench-cuda-ellipses" --reps 30
step bench-cuda-segments 90 "$dir/bin/bench-cuda-segments" --reps 30
step bench-cuda-lines 90 "$dir/bin/bench-cuda-lines" --reps 30
step bench-cuda-lanes 90 "$dir/bin/bench-cuda-lanes" --reps 30
# The whole chain in GStreamer (issue 4's frame-rate targets).
step bench-cuda-pipeline 200 "$dir/bin/bench-cuda-pipeline" --frames 300
# A machine whose driver is too old for the bundled CUDA runtime (CUDA 13:
# driver 580 and later), or no GPU at all: every test skips and every
# benchmark measures nothing, which is no check.
if grep -q "no CUDA device" "$log"; then
  summary="$summary\n  NO CUDA DEVICE ANSWERED: nothing was checked on a GPU ($(grep -m1 -o 'no CUDA device ([^)]*)' "$log" | head -1))"
  status=1
fi
printf "device check:%b\n" "$summary" | tee "$out/summary.txt" | tee -a "$log"
exit $status
