#!/bin/sh
# Regenerates the bundled demo clips in media/clips/ from vguide-render's
# approach sequences: 150 PNG frames 640x480 each -> H.264 (openh264) in MP4.
# Usage: media/make_clips.sh [BUILD_DIR]   (default: build; needs vguide-render built)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
render="$build/media/vguide-render"
[ -x "$render" ] || { echo "make_clips.sh: $render not found; build it first (ninja -C $build media/vguide-render)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for pattern in triangles cross; do
  "$render" video --pattern "$pattern" --frames 150 --width 640 --height 480 --seed 7 --out "$work/$pattern"
  gst-launch-1.0 -q multifilesrc location="$work/$pattern/%05d.png" index=0 stop-index=149 \
      caps="image/png,framerate=30/1" ! pngdec ! videoconvert ! video/x-raw,format=I420 \
    ! openh264enc bitrate=1500000 rate-control=bitrate gop-size=30 complexity=high \
    ! h264parse ! mp4mux ! filesink location="$here/clips/landing-$pattern.mp4"
  cp "$work/$pattern/truth.jsonl" "$here/clips/landing-$pattern.truth.jsonl"
done
ls -l "$here/clips"
