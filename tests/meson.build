# Test suites, one folder each; `meson test -C build` runs them all.
if not gtest_dep.found()
  if get_option('tests').enabled()
    error('tests: GoogleTest (libgtest-dev) not found')
  endif
  message('GoogleTest not found: tests are not built')
  subdir_done()
endif

shared_media_dir = meson.project_source_root() / '..' / 'shared' / 'media'
test_env = environment()
test_env.set('VGUIDE_SHARED_MEDIA', shared_media_dir)
test_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'plugins' / 'elements')
test_env.set('GST_REGISTRY', meson.project_build_root() / 'tests' / 'registry.bin')

subdir('unit')
subdir('elements')
subdir('pipeline')
subdir('bench')
subdir('cuda')
