usbl_add_gtest(test_dsp
  SOURCES test_wav_io.cpp test_replica.cpp test_waveforms.cpp test_matched_filter.cpp test_detection.cpp test_channel_health.cpp
  DEPENDS usbl::dsp)
