#!/bin/sh
# The device check's bundle, made HERE (this Debian 12 build machine) for a
# GPU machine that has the NVIDIA driver and nvcc but none of GStreamer,
# OpenCV, yaml-cpp or GoogleTest (the device tool's machines: nothing can be
# installed there). It holds, built here: the CUDA device tests, the CUDA
# benchmarks, the CUDA element tests, the vguide plugin and the GStreamer
# plugins those use, with every shared library they load except the C
# library's own (libc, libm, the loader) and the NVIDIA driver's (libcuda,
# which the machine has), in one .tar.xz under .device/ (keep it out of git:
# `echo /.device/ >> .git/info/exclude`). Nothing is built there, so the
# check's device time goes to the GPU.
#   sh cuda/device-bundle.sh [build-dir]   (build-dir relative to the repository root)
# Then on the GPU machine (the device tool's run, carry [".device"]):
#   sh cuda/device-run.sh
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=${1:-build}
if ! ninja -C "$build" > /tmp/vguide-bundle-build.log 2>&1; then
  cat /tmp/vguide-bundle-build.log
  exit 1
fi
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/lib" "$stage/gst"

# The programs: each device test and benchmark, the element tests that
# run CUDA elements, and vguide (configs/landing-cuda.yaml on the bundled
# clip: its summary gives the frame rate and the GPU waits).
# (ldd reads the originals: a build's programs find our own libraries
# through their run paths, relative to where they were built.)
sources="$stage/sources"
: > "$sources"
for f in "$build"/tests/cuda/test_cuda_*_device "$build"/tests/bench/bench-cuda-* \
         "$build"/tests/elements/test_elements_cuda "$build"/tests/elements/test_device_memory \
         "$build"/pipeline/vguide; do
  if [ -f "$f" ] && [ -x "$f" ]; then
    cp "$f" "$stage/bin/"
    echo "$f" >> "$sources"
  fi
done
# The plugins: ours, and GStreamer's that the tests and the pipeline
# benchmark put in their pipelines (appsrc/appsink, queue/tee/fakesink,
# videoconvert/videoscale, videotestsrc, cudaupload from nvcodec, and the
# ones below).
gst_dir=$(pkg-config --variable=pluginsdir gstreamer-1.0)
cp "$build/plugins/elements/libgstvguide.so" "$stage/gst/"
echo "$build/plugins/elements/libgstvguide.so" >> "$sources"
# The bundled clip's demuxer, parser and an H.264 decoder (OpenH264's: a
# few MB, where FFmpeg's brings 50 MB of libraries; both give the clip's
# frames to the byte); and for the element tests' rendered frames, written
# as PNG, multifilesrc, pngdec and imagefreeze; for vguide's file source,
# decodebin and the type finders.
for p in coreelements app videoconvertscale videotestsrc nvcodec isomp4 videoparsersbad openh264 multifile png \
    imagefreeze playback typefindfunctions; do
  cp "$gst_dir/libgst$p.so" "$stage/gst/"
  echo "$gst_dir/libgst$p.so" >> "$sources"
done
scanner=$(pkg-config --variable=pluginscannerdir gstreamer-1.0 2>/dev/null || true)
[ -n "$scanner" ] && [ -x "$scanner/gst-plugin-scanner" ] && cp "$scanner/gst-plugin-scanner" "$stage/bin/"

# Every library they load, by name, but the C library's and the driver's.
missing=$(while read -r f; do ldd "$f" 2>/dev/null | awk '$2 == "=>" && $3 == "not" {print $1}'; done < "$sources")
if [ -n "$missing" ]; then
  echo "libraries not found here: $missing"
  exit 1
fi
# glibc's own libraries (libresolv and the rest use its private symbols)
# must be the machine's; so must the driver's.
while read -r f; do
  ldd "$f" 2>/dev/null | awk '$2 == "=>" && $3 ~ /^\// {print $1, $3}'
done < "$sources" | sort -u | while read -r name path; do
  case "$name" in
    libc.so.*|libm.so.*|libdl.so.*|libpthread.so.*|librt.so.*|ld-linux*|libresolv.so.*|libutil.so.*|libanl.so.*|\
    libnsl.so.*|libmvec.so.*|libBrokenLocale.so.*|libthread_db.so.*|libnss_*|libc_malloc_debug.so.*|\
    libcuda.so*|libnvidia*) continue ;;
  esac
  [ -e "$stage/lib/$name" ] || cp -L "$path" "$stage/lib/$name"
done
# The CUDA runtime the programs were linked with (libcudart, already among
# them) matches the machine's driver when the driver is as new as the
# toolkit here (CUDA 13: driver 580 and later).
rm "$sources"
strip --strip-unneeded "$stage"/bin/* "$stage"/gst/*.so "$stage"/lib/* 2>/dev/null || true
mkdir -p "$root/.device"
tar -C "$stage" -cJf "$root/.device/bundle.tar.xz" .
git -C "$root" rev-parse HEAD > "$root/.device/commit"
ls -l "$root/.device"
echo "carry .device; on the GPU machine: sh cuda/device-run.sh"
