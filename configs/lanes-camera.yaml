# Lane detection live from a car's forward V4L2 camera: the annotated picture
# on the screen, the ego lane as JSON Lines.
#
#   vguide run configs/lanes-camera.yaml
#   vguide run configs/lanes-camera.yaml --var camera=/dev/video2 --var output=-
#   vguide run configs/lanes-camera.yaml --set lanes.camera-height=1.3 \
#       --set lanes.camera-pitch=3 --set lanes.focal-length=1000
#
# The warp's default quad fits a dash camera on the car's centre line looking
# level down the lane; a camera mounted otherwise needs its own quad, or its
# height, pitch and focal length (see gst-inspect-1.0 vglanefinder). A lens
# with visible distortion: calibrate it (vguide calibrate) and add
#   {element: vgundistort, properties: {calibration: camera.yaml}}
# before the lane finder. Ctrl-C ends the stream cleanly.
description: lane detection on a live camera, overlay on screen plus JSON Lines

source:
  camera: '${camera:-/dev/video0}'

pipeline:
  - videoconvert
  - {element: vglanefinder, name: lanes}
  - tee:
      name: split
      branches:
        detections:
          - element: vgdetectionsink
            name: detections
            properties: {location: '${output:-lanes-camera.jsonl}'}
        screen:
          - vgoverlay
          - videoconvert
          # A live display: drop frames rather than fall behind the camera.
          - {element: autovideosink, properties: {sync: false}}
