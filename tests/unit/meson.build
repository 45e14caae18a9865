# tests/unit

# media: pattern renderer and synthetic scenes
test('media', executable('test_media', 'test_media.cpp', dependencies : [vgmedia_dep, gtest_dep]),
  suite : 'unit')

# vision: each landing stage, then the whole chain, on rendered scenes with known truth
test('vision', executable('test_vision', 'test_vision.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)
