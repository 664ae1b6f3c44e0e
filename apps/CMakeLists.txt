add_executable(usbl main.cpp cmd_influence.cpp cmd_process.cpp cmd_calibrate.cpp cmd_simulate.cpp
                    cmd_validate.cpp
                    cmd_soundspeed.cpp
                    cmd_geometry.cpp
                    cmd_export.cpp cmd_import.cpp
                    cmd_plan.cpp)
target_link_libraries(usbl PRIVATE usbl::core usbl::dsp usbl::array usbl::positioning usbl::ocean usbl::io usbl::frontend usbl::calibration usbl::simulation usbl::design CLI11::CLI11 usbl_warnings)
target_include_directories(usbl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
