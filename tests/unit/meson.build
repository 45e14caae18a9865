# tests/unit

# media: pattern renderer and synthetic scenes
test('media', executable('test_media', 'test_media.cpp', dependencies : [vgmedia_dep, gtest_dep]),
  suite : 'unit')

# vision: each landing stage, then the whole chain, on rendered scenes with known truth
test('vision', executable('test_vision', 'test_vision.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)

# edges: the segment finder's area downscale against OpenCV's
test('edges', executable('test_edges', 'test_edges.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 60)

# small rings: far pads found in the fine mask's enclosed pockets
test('small-rings', executable('test_small_rings', 'test_small_rings.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)

# mbzirc: real aerial photos of the MBZIRC pad (skipped when ../shared/media is absent)
test('mbzirc', executable('test_mbzirc', 'test_mbzirc.cpp', dependencies : [vgvision_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)

# lanes: camera calibration on the Udacity chessboard photos (skipped when ../shared/media is absent)
test('lanes-calibration', executable('test_lanes_calibration', 'test_lanes_calibration.cpp',
    dependencies : [vglanes_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 180)

# pose: the target in metres from the ring or the figure, against the scenes' own geometry
test('pose', executable('test_pose', 'test_pose.cpp', dependencies : [vgpose_dep, vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)

# lanes: the lane finder on the Udacity dash-camera stills and clip (skipped when ../shared/media is absent)
test('lanes-footage', executable('test_lanes_footage', 'test_lanes_footage.cpp',
    dependencies : [vglanes_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 180)

# tracker: smoothing, prediction, jump rejection, search region
test('pose-tracker', executable('test_pose_tracker', 'test_pose_tracker.cpp', dependencies : [vgpose_dep, gtest_dep]),
  suite : 'unit')

# mavlink: LANDING_TARGET and HEARTBEAT framing against the specification
test('mavlink', executable('test_mavlink', 'test_mavlink.cpp', dependencies : [vgpose_dep, gtest_dep]),
  suite : 'unit')

# lanes: the lane finder on generated roads with truth, and over frames
test('lanes', executable('test_lanes', 'test_lanes.cpp', dependencies : [vgroad_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 120)

# far rings: pads a few tens of pixels across, the figure compared with the drawing
test('far-rings', executable('test_far_rings', 'test_far_rings.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env)

# ring reads: the rings' search and decision read the frame only inside each ring's read box
# (what vgcudasegmentfinder copies down of a tracked frame's gray)
test('ring-reads', executable('test_ring_reads', 'test_ring_reads.cpp', dependencies : [vgvision_dep, vgmedia_dep, gtest_dep]),
  suite : 'unit', env : test_env, timeout : 180)
