usbl_add_gtest(test_dsp
  SOURCES test_wav_io.cpp test_replica.cpp test_waveforms.cpp test_matched_filter.cpp test_detection.cpp test_channel_health.cpp
  DEPENDS usbl::dsp)
# The kernels with AVX2 variants (dsp/src/cpu_features.hpp) once more on their plain loops, so
# that an AVX2 machine tests both variants.
gtest_discover_tests(test_dsp DISCOVERY_TIMEOUT 60 TEST_PREFIX "plain_loops."
  TEST_FILTER "ChannelHealth.*:Detection.*:MatchedFilter.*:*Baseband*:*FractionalDelay*"
  PROPERTIES ENVIRONMENT "USBL_SOURCE_DIR=${PROJECT_SOURCE_DIR};USBL_DSP_NO_AVX2=1")
