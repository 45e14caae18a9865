# Landing-pad detection on a video file: detections as JSON Lines and an
# annotated copy of the video.
#
#   vguide run configs/landing-file.yaml
#   vguide run configs/landing-file.yaml --var input=flight.mp4 \
#       --var output=flight.jsonl --var video=flight-annotated.mkv
#   vguide run configs/landing-file.yaml --var video=    # no video recorded
#
# Paths are relative to the directory vguide runs in (the repository root for
# the defaults). Any container GStreamer can decode works; audio is ignored.
description: landing-pad detection on a file, JSON Lines plus annotated video

source:
  # file: -> filesrc ! decodebin, only the video stream is used.
  file: '${input:-media/clips/landing-triangles.mp4}'

pipeline:
  - videoconvert
  # The whole landing detector (binarize ! ellipses ! segments ! lines !
  # patterns) as one element; its properties are those of its stages.
  - {element: vglandingdetector, name: detector}
  - tee:
      name: split
      branches:
        # One line per frame, even when nothing is found ("-" is stdout).
        detections:
          - element: vgdetectionsink
            name: detections
            properties: {location: '${output:-landing.jsonl}'}
        # The annotated video. `when:` drops the branch when its value is
        # empty (or false/no/off/0): `--var video=` records none.
        video:
          when: '${video:-landing-annotated.mkv}'
          pipeline:
            - vgoverlay
            - videoconvert
            - {element: openh264enc, properties: {bitrate: 4000000}}
            - h264parse
            - matroskamux
            - element: filesink
              name: video-file
              properties: {location: '${video:-landing-annotated.mkv}'}
