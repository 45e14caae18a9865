# Landing-pad detection on a numbered image sequence (PNG or JPEG, chosen by
# the extension): detections as JSON Lines.
#
#   vguide run configs/landing-images.yaml --var images='shots/frame%05d.png'
#   vguide run configs/landing-images.yaml \
#       --var images='../shared/media/landing/mbzirc-castacks/2017-01-29-18-11-10-01/frame%04d.jpg' \
#       --var first=49 --var output=mbzirc.jsonl
#
# The sequence starts at number ${first} and ends at the first missing file.
description: landing-pad detection on an image sequence, JSON Lines

source:
  images: '${images:-frames/frame%05d.png}'
  start-index: '${first:-0}'
  # Images carry no timing; this rate stamps them for the JSON Lines' pts_ns.
  framerate: '${framerate:-10/1}'

pipeline:
  - videoconvert
  - {element: vglandingdetector, name: detector}
  - element: vgdetectionsink
    name: detections
    properties: {location: '${output:-landing-images.jsonl}'}
