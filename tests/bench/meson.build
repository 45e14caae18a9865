# Benchmarks: they print numbers, they are not timed tests. See tests/bench/README.md.
bench_baseline = static_library('vgbench-baseline', 'thesis_baseline.cpp',
  dependencies : [vgvision_dep])

executable('bench-landing-quality', 'landing_quality.cpp',
  link_with : bench_baseline,
  include_directories : include_directories('../cuda'),  # ring_grid.h: --cuda-rings
  dependencies : [vgvision_dep, vgmedia_dep, vgcuda_ops_dep])

executable('bench-landing-speed', 'landing_speed.cpp',
  link_with : bench_baseline,
  dependencies : [vgvision_dep, vgmedia_dep])

executable('bench-mbzirc', 'mbzirc.cpp',
  link_with : bench_baseline,
  include_directories : include_directories('../cuda'),  # ring_grid.h: --cuda-rings
  dependencies : [vgvision_dep, vgcuda_ops_dep])

# How often a tracked frame needs the segment stage's second try (issue 4).
executable('bench-tracked-tries', 'tracked_tries.cpp',
  cpp_args : ['-DVGUIDE_MEDIA_DIR="@0@"'.format(meson.project_source_root() / 'media')],
  dependencies : [vgvision_dep])

# Pose error by distance and tilt on a rendered approach, jitter with and
# without tracking, tracked-region cost against a full search (issue 6).
executable('bench-pose-approach', 'pose_approach.cpp',
  dependencies : [vgpose_dep, vgvision_dep, vgmedia_dep])

# Lanes: quality on generated roads, speed on the Udacity clip (or generated frames).
executable('bench-lanes-quality', 'lanes_quality.cpp',
  dependencies : [vgroad_dep])

executable('bench-lanes-speed', 'lanes_speed.cpp',
  dependencies : [vgroad_dep])

# The binarize stage on the GPU against the CPU (issue 4); needs a CUDA build.
if have_vgcuda
  executable('bench-cuda-binarize', 'cuda_binarize.cpp',
    dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep])
  executable('bench-cuda-ellipses', 'cuda_ellipses.cpp',
    dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep])
  executable('bench-cuda-segments', 'cuda_segments.cpp',
    dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep])
  executable('bench-cuda-pipeline', 'cuda_pipeline.cpp',
    cpp_args : ['-DVGUIDE_PLUGIN_DIR="@0@"'.format(meson.project_build_root() / 'plugins' / 'elements')],
    dependencies : [vgcuda_dep, vgmedia_dep, gst_dep, gstapp_dep, gstvideo_dep, opencv_dep])
  executable('bench-cuda-lines', 'cuda_lines.cpp',
    dependencies : [vgcuda_dep, vgvision_dep, vgmedia_dep])
  executable('bench-cuda-lanes', 'cuda_lanes.cpp',
    dependencies : [vgcuda_dep, vglanes_dep, vgroad_dep])
endif
