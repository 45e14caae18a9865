# plugins/meta: the analysis metadata, the one public API applications read
# (pkg-config vguide-meta-1.0). C, so any application can use it.
cc = meson.get_compiler('c')
vgmeta_lib = shared_library('vguide-meta-' + api_version,
  'vgmeta.c',
  include_directories : include_directories('.'),
  dependencies : [gst_dep, gstvideo_dep, cc.find_library('m', required : false)],
  c_args : ['-DG_LOG_DOMAIN="vguide-meta"'],
  version : meson.project_version(),
  install : true)

install_headers('vguide/vgmeta.h', subdir : 'vguide-' + api_version / 'vguide')

pkgconfig = import('pkgconfig')
pkgconfig.generate(vgmeta_lib,
  name : 'vguide-meta-' + api_version,
  description : 'vguide analysis metadata: landing-pattern detections on GStreamer buffers',
  subdirs : 'vguide-' + api_version,
  requires : ['gstreamer-1.0', 'gstreamer-video-1.0'])

vgmeta_dep = declare_dependency(link_with : vgmeta_lib,
  include_directories : include_directories('.'),
  dependencies : [gst_dep, gstvideo_dep])

# The landing target in metres (issue 6): vguide/vgposemeta.h, its own small
# library (pkg-config vguide-pose-meta-1.0) beside the analysis meta.
vgposemeta_lib = shared_library('vguide-pose-meta-' + api_version,
  'vgposemeta.c',
  include_directories : include_directories('.'),
  dependencies : [gst_dep, gstvideo_dep],
  c_args : ['-DG_LOG_DOMAIN="vguide-pose-meta"'],
  version : meson.project_version(),
  install : true)

install_headers('vguide/vgposemeta.h', subdir : 'vguide-' + api_version / 'vguide')

pkgconfig.generate(vgposemeta_lib,
  name : 'vguide-pose-meta-' + api_version,
  description : 'vguide pose metadata: the landing target in metres and its track on GStreamer buffers',
  subdirs : 'vguide-' + api_version,
  requires : ['gstreamer-1.0', 'gstreamer-video-1.0'])

vgposemeta_dep = declare_dependency(link_with : vgposemeta_lib,
  include_directories : include_directories('.'),
  dependencies : [gst_dep, gstvideo_dep])
