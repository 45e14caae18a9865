# tests/cuda: the CUDA stages (issue 4). The grid tests run the kernels'
# per-thread functions on the CPU and always run; the device tests skip
# without a GPU ("no CUDA device: skipped").
test('cuda-binarize-grid', executable('test_cuda_binarize_grid', 'test_binarize_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-label-grid', executable('test_cuda_label_grid', 'test_label_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-rings-grid', executable('test_cuda_rings_grid', 'test_rings_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-lanes-grid', executable('test_cuda_lanes_grid', 'test_lanes_grid.cpp',
    dependencies : [vgcuda_ops_dep, vglanes_dep, vgroad_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-edges-grid', executable('test_cuda_edges_grid', 'test_edges_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-pockets-grid', executable('test_cuda_pockets_grid', 'test_pockets_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-figure-grid', executable('test_cuda_figure_grid', 'test_figure_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-extent-grid', executable('test_cuda_extent_grid', 'test_extent_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-join-grid', executable('test_cuda_join_grid', 'test_join_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

# The hand-off goes through the analysis meta as the elements write and read
# it: vganalysis.cpp, the meta library and GStreamer (not the plugin).
test('cuda-handoff-grid', executable('test_cuda_handoff_grid', 'test_handoff_grid.cpp',
    '../../plugins/elements/vganalysis.cpp',
    include_directories : include_directories('../../plugins/elements', '../../plugins'),
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep, gst_dep, gstvideo_dep, vgmeta_dep,
                    opencv_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-match-grid', executable('test_cuda_match_grid', 'test_match_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-patch-grid', executable('test_cuda_patch_grid', 'test_patch_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-hough-grid', executable('test_cuda_hough_grid', 'test_hough_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-outline-grid', executable('test_cuda_outline_grid', 'test_outline_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 300)

test('cuda-refine-grid', executable('test_cuda_refine_grid', 'test_refine_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-refit-grid', executable('test_cuda_refit_grid', 'test_refit_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-decision-grid', executable('test_cuda_decision_grid', 'test_decision_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'cuda', env : test_env, timeout : 120)

test('cuda-houghp-grid', executable('test_cuda_houghp_grid', 'test_houghp_grid.cpp',
    dependencies : [vgcuda_ops_dep, vgvision_dep, vgmedia_dep, gtest_dep, dependency('threads')]),
  suite : 'cuda', env : test_env, timeout : 300)

if have_vgcuda
  test('cuda-binarize-device', executable('test_cuda_binarize_device', 'test_binarize_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-lanes-device', executable('test_cuda_lanes_device', 'test_lanes_device.cpp',
      dependencies : [vgcuda_dep, vglanes_dep, vgroad_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-edges-device', executable('test_cuda_edges_device', 'test_edges_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-rings-device', executable('test_cuda_rings_device', 'test_rings_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-pockets-device', executable('test_cuda_pockets_device', 'test_pockets_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-figure-device', executable('test_cuda_figure_device', 'test_figure_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-extent-device', executable('test_cuda_extent_device', 'test_extent_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-window-device', executable('test_cuda_window_device', 'test_window_device.cpp',
      dependencies : [vgcuda_dep, gtest_dep, opencv_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 60)
  test('cuda-decision-device', executable('test_cuda_decision_device', 'test_decision_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-match-device', executable('test_cuda_match_device', 'test_match_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-patch-device', executable('test_cuda_patch_device', 'test_patch_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-handoff-device', executable('test_cuda_handoff_device', 'test_handoff_device.cpp',
      '../../plugins/elements/vganalysis.cpp',
      include_directories : include_directories('../../plugins/elements', '../../plugins'),
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep, gst_dep, gstvideo_dep, vgmeta_dep,
                      opencv_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-join-device', executable('test_cuda_join_device', 'test_join_device.cpp',
      dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
  test('cuda-label-device', executable('test_cuda_label_device', 'test_label_device.cpp',
      dependencies : [vgcuda_dep, gtest_dep, opencv_dep]),
    suite : ['cuda', 'gpu'], env : test_env, timeout : 120)
endif
