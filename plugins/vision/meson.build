# The algorithms: plain C++ and OpenCV, no GStreamer type.
vgvision_sources = files(
  'types.cpp',
  'binarize.cpp',
  'ellipse_finder.cpp',
  'segment_finder.cpp',
  'line_joiner.cpp',
  'pattern_matcher.cpp',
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
  dependencies : [opencv_dep],
  include_directories : include_directories('..'),
  cpp_args : ['-O3'],
  pic : true)

vglanes_dep = declare_dependency(link_with : vglanes_lib,
  dependencies : [vgvision_dep])
