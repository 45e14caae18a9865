# Landing-pad detection live from a V4L2 camera: the annotated picture on the
# screen, detections as JSON Lines.
#
#   vguide run configs/landing-camera.yaml
#   vguide run configs/landing-camera.yaml --var camera=/dev/video2 --var output=-
#
# Ctrl-C ends the stream cleanly (the JSON Lines file is complete); a second
# Ctrl-C stops at once.
description: landing-pad detection on a live camera, overlay on screen plus JSON Lines

source:
  # camera: -> v4l2src device=...
  camera: '${camera:-/dev/video0}'

pipeline:
  # To ask the camera for a size, write this entry as
  #   {element: videoconvert, caps: 'video/x-raw,width=640,height=480'}
  - videoconvert
  - {element: vglandingdetector, name: detector}
  - tee:
      name: split
      branches:
        detections:
          - element: vgdetectionsink
            name: detections
            properties: {location: '${output:-landing-camera.jsonl}'}
        screen:
          - vgoverlay
          - videoconvert
          # A live display: drop frames rather than fall behind the camera.
          - {element: autovideosink, properties: {sync: false}}
