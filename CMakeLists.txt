cmake_minimum_required(VERSION 3.20)
project(aobox VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AOBOX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AOBOX_BUILD_BENCHMARKS "Build the Google Benchmark harness" ON)
option(AOBOX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

option(AOBOX_FUZZ "Build the libFuzzer target fuzz/fuzz_load_bake and its CTest run (needs clang)" OFF)

if(AOBOX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AOBOX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AOBOX_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(tools/test-sanitize.sh does)")
  endif()
  # Coverage instrumentation everywhere, so libFuzzer is guided by aobox's
  # own code; only fuzz/fuzz_load_bake links libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

# --- Dependencies: Debian 12 packages only (tools/install-deps.sh) -------------
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian's shared libtinygltf (README.Debian)

# Debian's OpenSubdivConfig.cmake imports a libosdCPU.a the package does not
# ship, so it fails even when not REQUIRED: find the header and library directly.
find_path(OPENSUBDIV_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OPENSUBDIV_CPU_LIBRARY osdCPU REQUIRED)
add_library(aobox_opensubdiv INTERFACE)
target_include_directories(aobox_opensubdiv INTERFACE ${OPENSUBDIV_INCLUDE_DIR})
target_link_libraries(aobox_opensubdiv INTERFACE ${OPENSUBDIV_CPU_LIBRARY})

find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

# MPI (Debian's libopenmpi-dev): `mpirun -n N aobox bake` shares one bake
# among N ranks (docs/scaling.md). Optional: without it the build and its
# tests are unchanged and the MPI tests are skipped.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  set(AOBOX_MPI_DEFAULT ON)
else()
  set(AOBOX_MPI_DEFAULT OFF)
endif()
option(AOBOX_MPI "Build with MPI: mpirun -n N aobox bake (on by default when CMake finds MPI)" ${AOBOX_MPI_DEFAULT})
if(AOBOX_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "AOBOX_MPI is on but CMake found no MPI (apt-get install libopenmpi-dev openmpi-bin)")
endif()

# --- The library ----------------------------------------------------------------
file(GLOB_RECURSE AOBOX_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
# One adapter for MPI: mpi_ranks.cpp with MPI, no_mpi_ranks.cpp without.
if(AOBOX_MPI)
  list(FILTER AOBOX_SOURCES EXCLUDE REGEX "/distribute/no_mpi_ranks\\.cpp$")
else()
  list(FILTER AOBOX_SOURCES EXCLUDE REGEX "/distribute/mpi_ranks\\.cpp$")
endif()
add_library(aobox_core STATIC ${AOBOX_SOURCES})
target_include_directories(aobox_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_include_directories(aobox_core PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(aobox_core PUBLIC AOBOX_VERSION="${PROJECT_VERSION}")
target_compile_options(aobox_core PRIVATE -Wall -Wextra)
target_link_libraries(aobox_core
  PUBLIC TBB::tbb
  PRIVATE embree OpenMeshCore OpenEXR::OpenEXR nlohmann_json::nlohmann_json fmt::fmt aobox_opensubdiv
          TinyGLTF::TinyGLTF)
if(AOBOX_MPI)
  target_link_libraries(aobox_core PRIVATE MPI::MPI_CXX)
endif()

# --- The CLI: a thin layer over the library ------------------------------------
file(GLOB AOBOX_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/aobox/*.cpp)
add_executable(aobox ${AOBOX_CLI_SOURCES})
target_compile_options(aobox PRIVATE -Wall -Wextra)
target_link_libraries(aobox PRIVATE aobox_core CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

if(AOBOX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(AOBOX_FUZZ)
  add_subdirectory(fuzz)
endif()

if(AOBOX_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
