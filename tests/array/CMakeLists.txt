usbl_add_gtest(test_array SOURCES test_geometry.cpp test_plane_wave.cpp test_array3d.cpp test_cycle_resolution.cpp test_cycle_prior.cpp DEPENDS usbl::array)
