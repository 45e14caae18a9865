# The algorithms: plain C++ and OpenCV, no GStreamer type.
vgvision_sources = files(
  'types.cpp',
  'geometry.cpp',
  'binarize.cpp',
  'ellipse_finder.cpp',
  'ring_valleys.cpp',
  'segment_finder.cpp',
  'edges.cpp',
  'line_joiner.cpp',
  'pattern_matcher.cpp',
  'figure_template.cpp',
  'landing_detector.cpp',
)

vgvision_lib = static_library('vgvision', vgvision_sources,
  dependencies : [opencv_dep],
  include_directories : include_directories('..'),
  cpp_args : ['-O3'],
  pic : true)

vgvision_dep = declare_dependency(link_with : vgvision_lib,
  include_directories : include_directories('..'),
  dependencies : [opencv_dep])

# Lane detection and camera calibration (issue 5): their own library, so the
# landing chain links none of it. vglanes_dep brings vgvision_dep along.
vglanes_lib = static_library('vglanes',
  'calibration.cpp',
  'lane_mask.cpp',
  'lane_warp.cpp',
  'lane_finder.cpp',
  dependencies : [opencv_dep],
  include_directories : include_directories('..'),
  cpp_args : ['-O3'],
  pic : true)

vglanes_dep = declare_dependency(link_with : vglanes_lib,
  dependencies : [vgvision_dep])

# Pose, tracking and MAVLink (issue 6): from detections in pixels to the
# target in metres and to the autopilot. A library of its own beside vgvision.
vgpose_lib = static_library('vgpose',
  'pose_estimator.cpp',
  'target_tracker.cpp',
  'mavlink_landing.cpp',
  dependencies : [opencv_dep, vgvision_dep],
  include_directories : include_directories('..'),
  cpp_args : ['-O3'],
  pic : true)

vgpose_dep = declare_dependency(link_with : vgpose_lib,
  include_directories : include_directories('..'),
  dependencies : [opencv_dep, vgvision_dep])
