# Installation-angle calibration (issue 5). Sources are added as the estimators land.
file(GLOB USBL_CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(USBL_CALIBRATION_SOURCES)
  usbl_add_library(calibration SOURCES ${USBL_CALIBRATION_SOURCES} DEPENDS usbl::positioning Eigen3::Eigen)
else()
  add_library(usbl_calibration INTERFACE)
  add_library(usbl::calibration ALIAS usbl_calibration)
  target_link_libraries(usbl_calibration INTERFACE usbl::positioning)
endif()
