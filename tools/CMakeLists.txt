# Validation programs: built with the project, run by hand (not by ctest).
add_executable(frontend_accuracy frontend_accuracy.cpp)
target_link_libraries(frontend_accuracy PRIVATE usbl::frontend usbl_warnings)

add_executable(process_benchmark process_benchmark.cpp)
target_link_libraries(process_benchmark PRIVATE usbl::frontend usbl::dsp usbl::io PkgConfig::FFTW3 usbl_warnings)

add_executable(survey_forms survey_forms.cpp)
target_link_libraries(survey_forms PRIVATE usbl::io usbl_warnings)

add_executable(array3d_accuracy array3d_accuracy.cpp)
target_link_libraries(array3d_accuracy PRIVATE usbl::frontend usbl_warnings)

add_executable(wahba_outliers wahba_outliers.cpp)
target_link_libraries(wahba_outliers PRIVATE usbl::calibration usbl_warnings)

add_executable(waveform_doppler waveform_doppler.cpp)
target_link_libraries(waveform_doppler PRIVATE usbl::dsp usbl_warnings)

add_executable(detection_false_alarm detection_false_alarm.cpp)
target_link_libraries(detection_false_alarm PRIVATE usbl::frontend usbl_warnings)
add_executable(synthetic_dump refactor/synthetic_dump.cpp)
target_link_libraries(synthetic_dump PRIVATE usbl::calibration usbl_warnings)
