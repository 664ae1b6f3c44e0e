usbl_add_library(positioning
  SOURCES
    src/rotations.cpp src/frames.cpp src/fix_geometry.cpp src/error_budget.cpp src/influence.cpp
    src/atomic_file.cpp src/csv.cpp src/navigation.cpp src/fixes.cpp src/config.cpp src/yaml_reader.cpp
    src/ping_processor.cpp src/motion_correction.cpp src/sound_speed.cpp src/sound_profile.cpp
  DEPENDS usbl::dsp usbl::array Eigen3::Eigen yaml-cpp)
