usbl_add_gtest(test_io SOURCES test_config.cpp test_config_edit.cpp test_fixes.cpp test_config_paths.cpp
                             test_navigation_file.cpp test_survey.cpp test_plan_file.cpp test_reference_track.cpp
                             test_reply_yaml.cpp DEPENDS usbl::io)
