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
