# tests/elements: each element under GstHarness, the meta through queue, tee,
# videoconvert and videoscale, the sink's exact output, the bin end to end,
# and an application reading detections with the meta library alone.
if not gstcheck_dep.found()
  message('gstreamer-check-1.0 not found: element tests are not built')
  subdir_done()
endif

elements_test_common = files('element_test.cpp')
vision_headers = include_directories('../../plugins')

foreach name : ['stages', 'meta', 'sink', 'bin', 'search_region', 'decision']
  test('elements-' + name,
    executable('test_elements_' + name, 'test_' + name + '.cpp', elements_test_common,
      include_directories : vision_headers,
      dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, vgmeta_dep, vgmedia_dep,
                      vgvision_dep, opencv_dep, gtest_dep]),
    env : test_env, suite : 'elements', timeout : 120, depends : vguide_plugin)
endforeach

# When a joiner or matcher may take the segment stage's decision, through a
# real meta (vgdecision.cpp, vganalysis.cpp, the meta library): not the plugin.
test('elements-decision-take',
  executable('test_elements_decision_take', 'test_decision_take.cpp',
    '../../plugins/elements/vgdecision.cpp', '../../plugins/elements/vganalysis.cpp',
    include_directories : include_directories('../../plugins/elements', '../../plugins'),
    dependencies : [gst_dep, gstvideo_dep, vgmeta_dep, vgvision_dep, vgmedia_dep, opencv_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 120)

# The CUDA elements, when the plugin has them (GPU comparisons skip without a device).
if vguide_cuda_sources.length() > 0
  test('elements-cuda',
    executable('test_elements_cuda', 'test_cuda_elements.cpp', elements_test_common,
      include_directories : vision_headers,
      cpp_args : ['-DGST_USE_UNSTABLE_API'],
      dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, vgmeta_dep, vgmedia_dep,
                      vgvision_dep, vgroad_dep, opencv_dep, gtest_dep, vgcuda_dep, gstcuda_dep]),
    env : test_env, suite : ['elements', 'cuda', 'gpu'], timeout : 400, depends : vguide_plugin)
endif

# The device memories the CUDA stages keep their masks in, with a stand-in
# device in host memory: runs everywhere.
test('elements-device-memory',
  executable('test_device_memory', 'test_device_memory.cpp', '../../plugins/elements/vgdevicememory.cpp',
    include_directories : vision_headers,
    dependencies : [gst_dep, gstvideo_dep, vgmeta_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 60)

# Links the meta library, GStreamer and the pattern renderer: not the plugin.
test('elements-app-meta',
  executable('test_app_meta', 'test_app_meta.cpp',
    dependencies : [gst_dep, gstapp_dep, vgmeta_dep, vgmedia_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 120, depends : vguide_plugin)

# vglanefinder: empty road, bad warp, the Udacity clip to JSON Lines (skipped without ../shared/media)
test('elements-lanes',
  executable('test_elements_lanes', 'test_lanes_element.cpp', elements_test_common,
    include_directories : vision_headers,
    cpp_args : ['-DVGUIDE_BINARY="@0@"'.format(vguide_exe.full_path()),
                '-DVGUIDE_CONFIGS_DIR="@0@"'.format(meson.project_source_root() / 'configs')],
    dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, vgmeta_dep, vgmedia_dep,
                    vgroad_dep, vgvision_dep, opencv_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 120, depends : [vguide_plugin, vguide_exe])

# vgmavlinksink decoded by node-mavlink (npm, skipped without it) and vgposeestimator
test('elements-mavlink',
  executable('test_elements_mavlink', 'test_mavlink_sink.cpp', elements_test_common,
    include_directories : vision_headers,
    dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, vgmeta_dep, vgposemeta_dep, vgmedia_dep,
                    vgpose_dep, vgvision_dep, opencv_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 300, depends : vguide_plugin)

# vgundistort and vguide calibrate on the Udacity chessboard photos (skipped without ../shared/media)
test('elements-lanes-undistort',
  executable('test_elements_lanes_undistort', 'test_lanes_undistort.cpp', elements_test_common,
    include_directories : vision_headers,
    cpp_args : ['-DVGUIDE_BINARY="@0@"'.format(vguide_exe.full_path())],
    dependencies : [gst_dep, gstvideo_dep, gstapp_dep, gstcheck_dep, vgmeta_dep, vgmedia_dep,
                    vglanes_dep, opencv_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 180, depends : [vguide_plugin, vguide_exe])

# The bundled demo clips through vglandingdetector, against their truth
test('elements-clips',
  executable('test_elements_clips', 'test_clips.cpp',
    dependencies : [gst_dep, gstapp_dep, vgmeta_dep, gtest_dep]),
  env : test_env, suite : 'elements', timeout : 180, depends : vguide_plugin)
