project('vguide', 'cpp', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0',
  default_options : ['cpp_std=c++17', 'warning_level=2', 'buildtype=release', 'b_ndebug=if-release'])

api_version = '1.0'
gst_req = '>= 1.22'

gst_dep       = dependency('gstreamer-1.0', version : gst_req)
gstbase_dep   = dependency('gstreamer-base-1.0', version : gst_req)
gstvideo_dep  = dependency('gstreamer-video-1.0', version : gst_req)
gstapp_dep    = dependency('gstreamer-app-1.0', version : gst_req)
gstcheck_dep  = dependency('gstreamer-check-1.0', version : gst_req, required : false)
opencv_dep    = dependency('opencv4', version : '>= 4.5')
yamlcpp_dep   = dependency('yaml-cpp')
gtest_dep     = dependency('gtest', main : true, required : false)
thread_dep    = dependency('threads')

plugins_install_dir = get_option('libdir') / 'gstreamer-1.0'

add_project_arguments('-DGST_USE_UNSTABLE_API', language : ['c', 'cpp'])
# No fused multiply-adds (GCC fuses by default where the target has them, as
# aarch64 does): every float operation rounds on its own, as the CUDA
# kernels' do (--fmad=false), so the CPU stages and the kernels' per-thread
# code give the same answers on any host.
add_project_arguments(meson.get_compiler('cpp').get_supported_arguments('-ffp-contract=off'), language : 'cpp')
add_project_arguments(meson.get_compiler('c').get_supported_arguments('-ffp-contract=off'), language : 'c')
add_project_arguments('-DVGUIDE_SOURCE_ROOT="@0@"'.format(meson.project_source_root()), language : ['c', 'cpp'])

# cuda first: the plugin registers the CUDA elements when they were built.
subdir('cuda')
subdir('plugins')
subdir('media')
subdir('pipeline')
subdir('tests')
