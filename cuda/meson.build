# cuda: the CUDA variants of the stages (issue 4); see README.md in this folder.
# Defines have_vgcuda and vgcuda_dep (a not-found dependency without CUDA).
cuda_opt = get_option('cuda')
have_vgcuda = false
vgcuda_dep = dependency('', required : false)

vgcuda_sources = [
  'cuda_binarize.cu',
  'cuda_lanes.cu',
  'cuda_edges.cu',
  'cuda_pockets.cu',
  'cuda_rings.cu',
  'cuda_extent.cu',
  'cuda_window.cu',
  'cuda_decision.cu',
  'kernels/decision_kernels.cu',
  'kernels/extent_kernels.cu',
  'cuda_figures.cu',
  'cuda_join.cu',
  'cuda_match.cu',
  'cuda_patches.cu',
  'kernels/hough_kernels.cu',
  'kernels/houghp_kernels.cu',
  'kernels/refine_kernels.cu',
  'kernels/refit_kernels.cu',
  'kernels/outline_kernels.cu',
  'kernels/patch_kernels.cu',
  'kernels/match_kernels.cu',
  'kernels/line_kernels.cu',
  'kernels/figure_kernels.cu',
  'kernels/pocket_kernels.cu',
  'kernels/edge_kernels.cu',
  'kernels/binarize_kernels.cu',
  'kernels/label_kernels.cu',
  'kernels/ring_kernels.cu',
  'kernels/arc_kernels.cu',
  'kernels/lane_kernels.cu',
]

if get_option('cuda-emulator')
  # vguide's CUDA emulator (emulator/README.md): the same sources compiled
  # by the C++ compiler, their device paths taken (__CUDACC__,
  # __CUDA_ARCH__), against the emulator's cuda_runtime.h, and run on the
  # CPU by its libcuda.so.1 (the runtime API, and the driver API libgstcuda
  # loads). The toolkit's headers are still needed: libgstcuda's include
  # cuda.h.
  cuda_headers = dependency('cuda', required : true).partial_dependency(compile_args : true, includes : true)
  vgcuda_emu_inc = include_directories('emulator/include')
  vgcuda_emu_lib = shared_library('cuda',
    'emulator/emulator.cpp', 'emulator/runtime.cpp', 'emulator/driver.cpp',
    include_directories : vgcuda_emu_inc,
    soversion : '1',
    install : false)
  vgcuda_units = []
  foreach source : vgcuda_sources
    vgcuda_units += configure_file(input : 'emulator/unit.cpp.in',
      output : 'emu_' + source.replace('/', '_').replace('.cu', '.cpp'),
      configuration : {'SOURCE' : meson.current_source_dir() / source})
  endforeach
  vgcuda_lib = static_library('vgcuda', vgcuda_units,
    cpp_args : ['-D__CUDACC__', '-D__CUDA_ARCH__=900', '-DGST_USE_UNSTABLE_API', '-Wno-unused-function'],
    include_directories : [vgcuda_emu_inc, include_directories('.')],
    link_with : vgcuda_emu_lib,
    pic : true)
  vgcuda_dep = declare_dependency(link_with : [vgcuda_lib, vgcuda_emu_lib],
    include_directories : [vgcuda_emu_inc, include_directories('.')],
    dependencies : [cuda_headers])
  have_vgcuda = true
  summary({'CUDA emulator' : 'the CUDA stages run on the CPU (tests only)'}, section : 'Features')
elif add_languages('cuda', required : cuda_opt, native : false)
  # An explicit list (the cuda-architectures option; by default 7.5, 8.0,
  # 8.6, 8.9, 9.0 and PTX for 9.0): meson's 'Common' arch list names
  # architectures CUDA 13 dropped.
  vgcuda_arch_args = []
  vgcuda_arch_highest = 0
  foreach given : get_option('cuda-architectures')
    arch = given.strip()
    not_digits = arch
    foreach digit : ['0', '1', '2', '3', '4', '5', '6', '7', '8', '9']
      not_digits = not_digits.replace(digit, '')
    endforeach
    if arch == '' or not_digits != '' or arch.startswith('0') or arch.to_int() < 75
      error('cuda-architectures: "@0@" is not a compute capability CUDA builds for, such as 86 or 87 (digits, 75 or more)'.format(given))
    endif
    vgcuda_arch_args += '-gencode=arch=compute_@0@,code=sm_@0@'.format(arch)
    if arch.to_int() > vgcuda_arch_highest
      vgcuda_arch_highest = arch.to_int()
    endif
  endforeach
  if vgcuda_arch_args.length() == 0
    error('cuda-architectures is empty: name at least one compute capability (86, 87, 90, ...)')
  endif
  vgcuda_arch_args += '-gencode=arch=compute_@0@,code=compute_@0@'.format(vgcuda_arch_highest)
  cudart_dep = dependency('cuda', modules : ['cudart'], required : cuda_opt)
  if cudart_dep.found()
    vgcuda_lib = static_library('vgcuda', vgcuda_sources,
      # --fmad=false: no fused multiply-adds, so each float operation rounds
      # as the CPU's does and the kernels' answers are the CPU's.
      cuda_args : vgcuda_arch_args + ['-DGST_USE_UNSTABLE_API', '-O3', '--fmad=false'],
      override_options : ['cuda_std=c++17'],
      dependencies : [cudart_dep],
      pic : true)
    vgcuda_dep = declare_dependency(link_with : vgcuda_lib,
      include_directories : include_directories('.'),
      dependencies : [cudart_dep])
    have_vgcuda = true
    summary({'CUDA architectures' : ' '.join(get_option('cuda-architectures')) + ' (PTX for ' +
             vgcuda_arch_highest.to_string() + ')'}, section : 'Features')
  endif
endif

# The per-thread functions alone, for the grid tests that run without a GPU.
vgcuda_ops_dep = declare_dependency(include_directories : include_directories('.'))

summary({'CUDA stages (vgcuda)' : have_vgcuda}, section : 'Features')
