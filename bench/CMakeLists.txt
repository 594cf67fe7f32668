# Google Benchmark harness for the hot paths (not part of the default test
# suite; only a quick smoke run is). Run: build/bench/aobox_bench
add_executable(aobox_bench bench_tracing.cpp bench_cache.cpp)
target_compile_options(aobox_bench PRIVATE -Wall -Wextra)
# embree directly: the plain rtcOccluded1 baseline is written against Embree's
# own API, so that it measures Embree and nothing of aobox's.
target_link_libraries(aobox_bench PRIVATE aobox_core embree benchmark::benchmark)
target_compile_definitions(aobox_bench PRIVATE AOBOX_BENCH_MESH="${CMAKE_SOURCE_DIR}/meshes/armadillo.ply")

if(AOBOX_BUILD_TESTS)
  # Smoke run: the small case (1024 points x 64 rays, 1 thread) of the
  # baseline and of every TraceMode, a few iterations each. It proves the
  # harness builds, loads its mesh and traces, and that every mode returns
  # exactly what plain rtcOccluded1 returns on the same rays (a mismatch is
  # reported by SkipWithError as "ERROR OCCURRED", which fails the test; so
  # does a filter that matches nothing).
  add_test(NAME aobox_bench_smoke
           COMMAND aobox_bench --benchmark_min_time=0.01 "--benchmark_filter=/points:1024/rays:64/threads:1/|BM_BoxVisibilityTest/8")
  set_tests_properties(aobox_bench_smoke PROPERTIES TIMEOUT 60 FAIL_REGULAR_EXPRESSION "ERROR OCCURRED;Failed to match")
endif()
