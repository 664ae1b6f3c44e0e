usbl_add_gtest(test_frontend SOURCES test_ping_processor.cpp test_sample_faults.cpp test_fix_placement.cpp
                             test_motion_correction.cpp test_integrity.cpp test_split_recording.cpp test_array3d_ping.cpp
                             test_waveforms.cpp test_cycle_aid.cpp test_cycle_chain.cpp test_detection_model.cpp DEPENDS usbl::frontend)
