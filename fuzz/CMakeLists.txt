# libFuzzer targets (clang only): each parser must turn any byte string into a value or a
# clean, file-naming error - never a crash, hang, leak or stray exception type.
foreach(target fuzz_config fuzz_navigation fuzz_fixes fuzz_wav fuzz_nmea_navigation fuzz_geodetic_navigation
               fuzz_vendor_log fuzz_reference_track)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE usbl::io usbl::dsp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
