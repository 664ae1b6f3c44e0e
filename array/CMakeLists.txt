usbl_add_library(array
  SOURCES src/geometry.cpp src/plane_wave.cpp
  DEPENDS Eigen3::Eigen)
