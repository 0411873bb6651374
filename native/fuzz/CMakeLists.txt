# The libFuzzer harnesses: one per native entry point that takes arrays. Each short run is a test
# (label fuzz); `fuzz_<name> -runs=10000000 corpus/<name>` is a long one (README).
set(ROTBLEND_FUZZ_SECONDS 60 CACHE STRING "Seconds each harness runs in the test suite")
foreach(name resample resample_many playback fit)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE rotblend_core)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  # new inputs go into the build's copy; the seeds in the repository are read, never written
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${name}
           COMMAND fuzz_${name} -max_total_time=${ROTBLEND_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
