# Benchmarks: they print numbers, they are not timed tests. See tests/bench/README.md.
bench_baseline = static_library('vgbench-baseline', 'thesis_baseline.cpp',
  dependencies : [vgvision_dep])

executable('bench-landing-quality', 'landing_quality.cpp',
  link_with : bench_baseline,
  dependencies : [vgvision_dep, vgmedia_dep])

executable('bench-landing-speed', 'landing_speed.cpp',
  link_with : bench_baseline,
  dependencies : [vgvision_dep, vgmedia_dep])

executable('bench-mbzirc', 'mbzirc.cpp',
  link_with : bench_baseline,
  dependencies : [vgvision_dep])
