# Lane detection on a video file or an image sequence from a car's forward
# camera: the ego lane as JSON Lines (the `lanes` field, ../shared/PATTERNS.md)
# and an annotated copy of the video (the lane area filled, the radius of
# curvature, the offset from the lane centre and the steering hint written).
#
#   vguide run configs/lanes-file.yaml
#   vguide run configs/lanes-file.yaml --var input=drive.mp4 \
#       --var output=drive.jsonl --var video=drive-annotated.mkv
#   vguide run configs/lanes-file.yaml --var input='frames/%05d.jpg'
#   vguide run configs/lanes-file.yaml --var video=    # no video recorded
#
# Paths are relative to the directory vguide runs in (the repository root for
# the defaults). A path with '%' is an image sequence; any container
# GStreamer can decode works otherwise, and its audio is ignored. The warp's
# defaults fit a dash camera on the car's centre line (the Udacity clips); for
# another camera set the lane finder's quad or camera-height, camera-pitch and
# focal-length, e.g. --set lanes.quad='0.15,1 0.43,0.64 0.57,0.64 0.85,1'.
description: lane detection on a file or image sequence, JSON Lines plus annotated video

# A bare path: '%' in it means an image sequence (stamped at 30 frames a
# second), anything else a file.
source: '${input:-../shared/media/lanes/udacity-lanelines-p1/solidWhiteRight.mp4}'

pipeline:
  - videoconvert
  - {element: vglanefinder, name: lanes}
  - tee:
      name: split
      branches:
        # One line per frame, "lanes": null when no lane is seen ("-" is stdout).
        detections:
          - element: vgdetectionsink
            name: detections
            properties: {location: '${output:-lanes.jsonl}'}
        # `when:` drops the branch when its value is empty: `--var video=` records none.
        video:
          when: '${video:-lanes-annotated.mkv}'
          pipeline:
            - vgoverlay
            - videoconvert
            - {element: openh264enc, properties: {bitrate: 4000000}}
            - h264parse
            - matroskamux
            - element: filesink
              name: video-file
              properties: {location: '${video:-lanes-annotated.mkv}'}
