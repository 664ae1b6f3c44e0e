# The acoustic front end: recording -> fixes in the array frame, and their placement in the
# vessel and local frames.
usbl_add_library(frontend
  SOURCES src/ping_processor.cpp src/motion_correction.cpp src/fix_placement.cpp src/resources.cpp src/integrity.cpp src/fix_summary.cpp src/recording_jobs.cpp src/split_recording.cpp
          src/processing_plan.cpp src/cycle_aid.cpp src/cycle_chain.cpp src/track_filter.cpp src/detection_model.cpp
  DEPENDS usbl::core usbl::dsp usbl::array usbl::positioning usbl::ocean usbl::io Eigen3::Eigen)
