# pipeline: YAML files and gst-launch strings -> a running pipeline; the CLI.
# See README.md in this folder.
vgpipeline_lib = static_library('vgpipeline',
  'description.cpp',
  'variables.cpp',
  'yaml_loader.cpp',
  'property_value.cpp',
  'validate.cpp',
  'build.cpp',
  'runner.cpp',
  dependencies : [gst_dep, yamlcpp_dep],
)

vgpipeline_dep = declare_dependency(
  link_with : vgpipeline_lib,
  include_directories : include_directories('.'),
  dependencies : [gst_dep, yamlcpp_dep],
)

# The plugin of this build tree, found without GST_PLUGIN_PATH.
vguide_plugin_build_dir = meson.project_build_root() / 'plugins' / 'elements'

vguide_exe = executable('vguide', 'vguide_main.cpp', 'calibrate_command.cpp',
  dependencies : [vgpipeline_dep, vglanes_dep],
  cpp_args : ['-DVGUIDE_PLUGIN_BUILD_DIR="@0@"'.format(vguide_plugin_build_dir)],
  install : true,
)
