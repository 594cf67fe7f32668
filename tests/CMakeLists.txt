find_package(GTest REQUIRED)
include(GoogleTest)

add_library(aobox_test_scenes STATIC scenes.cpp cli_support.cpp)
target_link_libraries(aobox_test_scenes PUBLIC aobox_core)
target_include_directories(aobox_test_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(aobox_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE aobox_test_scenes aobox_core GTest::gtest_main OpenMeshCore ${ARGN})
  target_compile_definitions(${name} PRIVATE
    AOBOX_BIN="$<TARGET_FILE:aobox>"
    AOBOX_MESHES="${CMAKE_SOURCE_DIR}/meshes"
    AOBOX_SHARED_MESHES="${CMAKE_SOURCE_DIR}/../shared/meshes"
    AOBOX_SOURCE="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

aobox_test(test_sampling)
aobox_test(test_mesh)
aobox_test(test_path)
aobox_test(test_dialects)
aobox_test(test_closed_forms)
aobox_test(test_cli)
add_dependencies(test_cli aobox)
aobox_test(test_metrics)
aobox_test(test_compare_render nlohmann_json::nlohmann_json)
target_include_directories(test_compare_render PRIVATE ${STB_INCLUDE_DIR})
add_dependencies(test_compare_render aobox)
aobox_test(test_subdivision)
add_dependencies(test_subdivision aobox)
aobox_test(test_cache)
aobox_test(test_cache_stages nlohmann_json::nlohmann_json)
aobox_test(test_sweep nlohmann_json::nlohmann_json)
add_dependencies(test_sweep aobox)
aobox_test(test_stability)
aobox_test(test_bad_input)
aobox_test(test_contact_and_scale)
target_compile_definitions(test_contact_and_scale PRIVATE AOBOX_FUZZ_CORPUS="${CMAKE_SOURCE_DIR}/fuzz/corpus")
add_dependencies(test_bad_input aobox)
aobox_test(test_compare_foreign OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
add_dependencies(test_compare_foreign aobox)
aobox_test(test_lightmap OpenEXR::OpenEXR)
target_include_directories(test_lightmap PRIVATE ${STB_INCLUDE_DIR})
add_dependencies(test_lightmap aobox)
aobox_test(test_gltf TinyGLTF::TinyGLTF)
add_dependencies(test_gltf aobox)

# MPI ranks and farm shards (issue 21): the MPI cases run mpirun and are
# skipped, with a message, when aobox is built without MPI.
aobox_test(test_distribute nlohmann_json::nlohmann_json)
add_dependencies(test_distribute aobox)
if(AOBOX_MPI)
  target_compile_definitions(test_distribute PRIVATE AOBOX_MPIEXEC="${MPIEXEC_EXECUTABLE}")
else()
  target_compile_definitions(test_distribute PRIVATE AOBOX_MPIEXEC="")
endif()

# Blender's Cycles through tools/blender-bake.sh: one small vertex bake and one
# small image bake, read back by `aobox compare`. Registered only when Blender
# is installed; label `blender`, left out of tools/test.sh (ctest -LE blender).
find_program(AOBOX_BLENDER blender)
if(AOBOX_BLENDER)
  add_test(NAME blender_bake_and_compare
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender_bake_check.sh $<TARGET_FILE:aobox>
                   ${CMAKE_SOURCE_DIR}/tools/blender-bake.sh ${CMAKE_SOURCE_DIR}/meshes)
  set_tests_properties(blender_bake_and_compare PROPERTIES LABELS blender TIMEOUT 600)
  # Blender imports aobox's glTF output with its colour attribute and
  # occlusion texture (tools/blender-gltf-check.sh; exit 2: numpy or the
  # sample model missing, reported as skipped). tools/test.sh runs it.
  add_test(NAME blender_gltf_import
           COMMAND ${CMAKE_SOURCE_DIR}/tools/blender-gltf-check.sh $<TARGET_FILE:aobox>)
  set_tests_properties(blender_gltf_import PROPERTIES LABELS blender TIMEOUT 300 SKIP_RETURN_CODE 2)
endif()
