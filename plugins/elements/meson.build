# plugins/elements: the vguide GStreamer plugin, one element per file.

# The CUDA elements, when the CUDA stages were built (cuda/meson.build) and
# libgstcuda (gst-plugins-bad's CUDA library) is there to share contexts.
vguide_cuda_sources = []
vguide_cuda_args = []
vguide_cuda_deps = []
if have_vgcuda
  gstcuda_dep = dependency('gstreamer-cuda-1.0', version : '>= 1.22', required : get_option('cuda'))
  if gstcuda_dep.found()
    vguide_cuda_sources = ['gstvgcudabinarize.cpp', 'gstvgcudaellipsefinder.cpp', 'gstvgcudalanefinder.cpp',
                           'gstvgcudasegmentfinder.cpp', 'gstvgcudapatternmatcher.cpp',
                           'gstvgcudalinejoiner.cpp',
                           'vgcudacommon.cpp']
    vguide_cuda_args = ['-DVGUIDE_HAVE_CUDA']
    vguide_cuda_deps = [vgcuda_dep, gstcuda_dep]
  endif
endif
summary({'CUDA elements (vgcudabinarize, vgcudaellipsefinder, vgcudasegmentfinder, vgcudalinejoiner, vgcudapatternmatcher, vgcudalanefinder)' : vguide_cuda_sources.length() > 0}, section : 'Features')
vguide_plugin = shared_module('gstvguide',
  'plugin.cpp',
  'vgcommon.cpp',
  'vganalysis.cpp',
  'vgdecision.cpp',
  'vgdevicememory.cpp',
  'gstvganalyzer.cpp',
  'gstvgbinarize.cpp',
  'gstvgellipsefinder.cpp',
  'gstvgsegmentfinder.cpp',
  'gstvglinejoiner.cpp',
  'gstvgpatternmatcher.cpp',
  'gstvgoverlay.cpp',
  'gstvgdetectionsink.cpp',
  'gstvglandingdetector.cpp',
  'gstvgposeestimator.cpp',
  'gstvgmavlinksink.cpp',
  'gstvglanefinder.cpp',
  'vglanecommon.cpp',
  'gstvgundistort.cpp',
  vguide_cuda_sources,
  cpp_args : ['-DVGUIDE_VERSION="@0@"'.format(meson.project_version())] + vguide_cuda_args,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, opencv_dep, vgmeta_dep, vgvision_dep, vglanes_dep, vgpose_dep, vgposemeta_dep] + vguide_cuda_deps,
  install : true,
  install_dir : plugins_install_dir)
