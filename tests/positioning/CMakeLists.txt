usbl_add_gtest(test_positioning
  SOURCES test_rotations.cpp test_frames.cpp test_fix_geometry.cpp test_influence.cpp test_error_budget.cpp
          test_config.cpp test_navigation.cpp test_fixes.cpp test_ping_processor.cpp test_sound_speed.cpp test_sound_profile.cpp test_sample_faults.cpp
  DEPENDS usbl::positioning)
