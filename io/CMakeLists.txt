# The files users give and get: system configuration, navigation, fixes, sound-speed profiles, gnuplot figures,
# and the survey data (WGS84/UTC navigation, NMEA logs, commercial USBL logs, exports).
# Debian's libgeographiclib-dev ships a find module (no config file) in its own folder.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${GeographicLib_LIBRARIES}")
endif()
usbl_add_library(io
  SOURCES src/config.cpp src/reply_yaml.cpp src/installation_yaml.cpp src/navigation_file.cpp src/fixes_file.cpp src/sound_profile_file.cpp
          src/geodesy.cpp src/utc_time.cpp src/nmea.cpp src/survey_navigation.cpp src/survey_export.cpp
          src/vendor_logs.cpp src/recording_time.cpp src/config_edit.cpp src/gnuplot_figure.cpp src/config_paths.cpp
          src/plausibility.cpp src/truth_file.cpp src/influence_figures.cpp src/plan_file.cpp
          src/reference_track.cpp
  DEPENDS usbl::core usbl::dsp usbl::array usbl::positioning usbl::ocean Eigen3::Eigen yaml-cpp
          GeographicLib::GeographicLib
  PRIVATE_DEPENDS nlohmann_json::nlohmann_json)
