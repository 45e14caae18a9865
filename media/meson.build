# media: pattern renderer, synthetic scenes and videos, bundled clips.
# vgmedia is the library tests and benchmarks link against (vgmedia_dep);
# vguide-render is its command line (see media/clips/README.md).
vgmedia_inc = include_directories('.', '../plugins')

vgmedia_lib = static_library('vgmedia',
  'render/pattern_geometry.cpp',
  'render/pattern_render.cpp',
  'scene/scene.cpp',
  include_directories : vgmedia_inc,
  dependencies : [opencv_dep, thread_dep])

vgmedia_dep = declare_dependency(
  link_with : vgmedia_lib,
  include_directories : vgmedia_inc,
  dependencies : [opencv_dep, thread_dep])

vguide_render = executable('vguide-render',
  'tools/vguide_render.cpp',
  dependencies : vgmedia_dep,
  install : true)

# media/road: synthetic road scenes with lane truth (vgroad_dep), for the
# lane tests and benchmarks.
vgroad_lib = static_library('vgroad', 'road/road.cpp', 'road/lane_score.cpp',
  include_directories : vgmedia_inc,
  dependencies : [vglanes_dep],
  cpp_args : ['-O2'])

vgroad_dep = declare_dependency(link_with : vgroad_lib,
  include_directories : vgmedia_inc,
  dependencies : [vglanes_dep])

vguide_road = executable('vguide-road', 'road/vguide_road.cpp',
  dependencies : vgroad_dep)
