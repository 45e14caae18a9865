# tests/unit

# media: pattern renderer and synthetic scenes
test('media', executable('test_media', 'test_media.cpp', dependencies : [vgmedia_dep, gtest_dep]),
  suite : 'unit')
