# Landing-pad detection on a video file with the CUDA stages: the frame goes
# up to the GPU once (in vgcudabinarize), the mask and the frame's gray stay
# there from stage to stage, and the detections come out as JSON Lines.
#
#   vguide run configs/landing-cuda.yaml --var input=flight.mp4 --var output=flight.jsonl
#   vguide run configs/landing-cuda.yaml --var device=auto    # the CPU when no GPU answers (the log says which)
#   vguide run configs/landing-cuda.yaml --var calibration=camera.yaml --var diameter=0.8   # poses in metres
#
# vgposeestimator tracks the pad: while it is tracked, the detector searches
# only the region around its next prediction and refits last frame's ring
# there on the GPU, where the ring stays for the segment stage, so a tracked
# frame waits for the GPU once (the summary's "GPU waits"). Without a
# calibration it warns once and the detections pass without a pose; the
# track and the search region work all the same.
#
# Needs a vguide built with CUDA (nvcc and libgstcuda) and an NVIDIA GPU:
# with device=cuda (the default here) and no device, it stops at start with
# a message saying so (use device=cpu or auto, or configs/landing-file.yaml).
description: landing-pad detection on a file with the CUDA stages, JSON Lines

source:
  file: '${input:-media/clips/landing-triangles.mp4}'

pipeline:
  - videoconvert
  - element: vglandingdetector
    name: detector
    properties: {device: '${device:-cuda}'}
  - element: vgposeestimator
    name: pose
    properties: {calibration: '${calibration:-}', diameter: '${diameter:-1.0}'}
  - element: vgdetectionsink
    name: detections
    properties: {location: '${output:-landing.jsonl}'}
