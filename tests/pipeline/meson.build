# tests/pipeline: the pipeline library and the vguide command.
pipeline_tests = executable('pipeline_tests',
  'support.cpp',
  'test_loader.cpp',
  'test_validation.cpp',
  'test_cli.cpp',
  'test_configs.cpp',
  dependencies : [vgpipeline_dep, gtest_dep, thread_dep],
  cpp_args : [
    '-DVGUIDE_BINARY="@0@"'.format(vguide_exe.full_path()),
    '-DVGUIDE_CONFIGS_DIR="@0@"'.format(meson.project_source_root() / 'configs'),
  ],
)

# One meson test per group, so that a failure says which part broke.
foreach group : ['YamlLoader', 'Variables', 'Validation', 'PropertyConversion', 'Cli', 'Configs']
  test('pipeline-' + group, pipeline_tests,
    args : ['--gtest_filter=' + group + '.*'],
    env : test_env,
    suite : 'pipeline',
    depends : vguide_exe,
    timeout : 300,
  )
endforeach

# configs/landing-cuda.yaml on the bundled clip: a GPU test (suite gpu: it
# runs under the CUDA emulator in .ci/test), skipped with a message without
# a CUDA device.
test('pipeline-CudaConfigs', pipeline_tests,
  args : ['--gtest_filter=CudaConfigs.*'],
  env : test_env,
  suite : ['pipeline', 'gpu'],
  depends : vguide_exe,
  timeout : 300,
)
