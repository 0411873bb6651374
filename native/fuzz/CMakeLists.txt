# The libFuzzer harnesses: one per native entry point that takes arrays. Each short run is a test
# (label fuzz); `fuzz_<name> -runs=10000000 corpus/<name>` is a long one (README).
# A fixed seed and count, from the seeds, and two of libFuzzer's defaults off that made runs differ:
# -reload=0 (it rereads its corpus on a timer) and -use_cmp=0 (the values its comparisons trace
# differ from run to run). So every run makes the same executions, and a test never fails by chance
# (a long run, with the defaults, explores further: docs/development.md).
set(ROTBLEND_FUZZ_RUNS 100000 CACHE STRING "Executions of each harness in the test suite")
foreach(name resample resample_many playback fit compare fcurve to_channels smooth)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE rotblend_core)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  # new inputs go into an empty copy in the build; the seeds in the repository are read, never written
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  add_test(NAME fuzz.${name}
           COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && exec '$<TARGET_FILE:fuzz_${name}>' -seed=1 \
-runs=${ROTBLEND_FUZZ_RUNS} -reload=0 -use_cmp=0 -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 '${work}' \
'${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}'")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 900)
endforeach()
