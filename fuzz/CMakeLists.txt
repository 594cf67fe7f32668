# libFuzzer over load -> check -> normals -> scene -> bake (AOBOX_FUZZ=ON, clang).
add_executable(fuzz_load_bake fuzz_load_bake.cpp)
target_compile_options(fuzz_load_bake PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_load_bake PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_load_bake PRIVATE aobox_core)

if(AOBOX_BUILD_TESTS)
  # A fixed number of inputs grown from the seed corpus (docs/stability.md),
  # the same every run: -seed_inputs reads the seeds without a corpus folder,
  # so nothing is written back, neither to fuzz/corpus nor to the build tree,
  # except a finding, left as crash-* / oom-* / timeout-* beside the binary.
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*)
  list(JOIN seeds "," seed_list)
  add_test(NAME fuzz_load_bake
           COMMAND fuzz_load_bake -runs=2000 -seed=1 -max_len=4096 -timeout=30 -rss_limit_mb=4096
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/ -seed_inputs=${seed_list}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_load_bake PROPERTIES TIMEOUT 1800)
endif()

# One libFuzzer target per format's pre-scan (src/mesh/prescan.h), each
# seeded with the corpus files of its suffix.
foreach(format off ply stl obj)
  add_executable(fuzz_prescan_${format} fuzz_prescan.cpp)
  target_compile_definitions(fuzz_prescan_${format} PRIVATE AOBOX_PRESCAN_FUZZ=fuzz_${format})
  target_compile_options(fuzz_prescan_${format} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_prescan_${format} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_prescan_${format} PRIVATE aobox_core)
  if(AOBOX_BUILD_TESTS)
    file(GLOB format_seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*.${format})
    list(JOIN format_seeds "," format_seed_list)
    add_test(NAME fuzz_prescan_${format}
             COMMAND fuzz_prescan_${format} -runs=20000 -seed=1 -max_len=4096 -timeout=30 -rss_limit_mb=2048
                     -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/ -seed_inputs=${format_seed_list}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz_prescan_${format} PROPERTIES TIMEOUT 1800)
  endif()
endforeach()
