cmake_minimum_required(VERSION 3.16)
project(kdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(KDEM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(KDEM_BUILD_PERF "Build the benchmarks in perf/" ON)
option(KDEM_NATIVE "Compile for this machine's CPU (-march=native: wider vectors; scripts/build turns it on)" OFF)
if(KDEM_NATIVE)
  # No fused multiply-adds: they would change the round-off, and they bought nothing measurable
  # (docs/performance.md). So a native build gives the portable build's bits, only faster.
  # GCC 12 tunes an unknown CPU for 256-bit vectors even where it has AVX-512 (this machine's Zen 5):
  # asked for 512, the colored sweep is another 11-17 % faster, with the same bits (docs/performance.md).
  # Where 512-bit code lowers the clock (older Intel server CPUs), configure with
  # -DKDEM_PREFER_VECTOR_WIDTH=256.
  set(KDEM_PREFER_VECTOR_WIDTH 512 CACHE STRING "Vector width GCC's own vectorization prefers in a native build")
  set_property(CACHE KDEM_PREFER_VECTOR_WIDTH PROPERTY STRINGS 128 256 512 none)
  if(NOT KDEM_PREFER_VECTOR_WIDTH MATCHES "^(128|256|512|none)$")
    message(FATAL_ERROR "KDEM_PREFER_VECTOR_WIDTH = '${KDEM_PREFER_VECTOR_WIDTH}': allowed are 128, 256, 512 or none")
  endif()
  add_compile_options(-march=native -ffp-contract=off -mprefer-vector-width=${KDEM_PREFER_VECTOR_WIDTH})
endif()
option(KDEM_SANITIZE "Build kdem, its tests and benchmarks with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(KDEM_SANITIZE)
  # Kokkos itself stays uninstrumented (it is a prebuilt library); every kdem translation unit is.
  # float-cast-overflow is part of clang's "undefined" but not of GCC's: asked for by name.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(Kokkos 3.4 REQUIRED)
message(STATUS "kdem: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR}")

# Version and git hash for provenance.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE KDEM_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT KDEM_GIT_HASH)
  set(KDEM_GIT_HASH "unknown")
endif()
configure_file(src/kdem/version.hpp.in ${CMAKE_BINARY_DIR}/generated/kdem/version.hpp @ONLY)

# kernels/: device code, depends on Kokkos and nothing else.
add_library(kdem_kernels INTERFACE)
target_include_directories(kdem_kernels INTERFACE ${CMAKE_SOURCE_DIR}/kernels)
target_link_libraries(kdem_kernels INTERFACE Kokkos::kokkos)

# Each kernel header must compile on its own with only Kokkos on the include path.
file(GLOB KDEM_KERNEL_HEADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/kdem/*.hpp)
set(KDEM_KERNEL_CHECK_SOURCES)
foreach(h ${KDEM_KERNEL_HEADERS})
  get_filename_component(name ${h} NAME_WE)
  set(src ${CMAKE_BINARY_DIR}/kernel_header_check/${name}.cpp)
  file(WRITE ${src}.in "#include \"kdem/${name}.hpp\"\n")
  configure_file(${src}.in ${src} COPYONLY)  # rewritten only when it changes: no rebuild per configure
  list(APPEND KDEM_KERNEL_CHECK_SOURCES ${src})
endforeach()
add_library(kdem_kernel_header_check OBJECT ${KDEM_KERNEL_CHECK_SOURCES})
target_link_libraries(kdem_kernel_header_check PRIVATE kdem_kernels)

# src/: host modules (config, scene, driver, output).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
enable_language(C)  # FindHDF5 test-compiles its C component with the C compiler
find_package(HDF5 REQUIRED COMPONENTS C)
# Config parsing and validation (toml++): host code without Kokkos, so its own library. In a CUDA
# build every target that links Kokkos is compiled by nvcc_wrapper, and toml++ 3.3 does not compile
# under nvcc (cudafe++ rewrites the noexcept(...) of one of its generic lambdas into code g++
# rejects); this library is compiled by the host compiler. Nothing outside it includes toml++
# except tests/golden_scene.cpp, which is built the same way.
add_library(kdem_config
  src/kdem/config_reader.cpp
  src/kdem/toml_writer.cpp
  src/kdem/scene_config.cpp
  src/kdem/hopper_config.cpp
  src/kdem/config_patch.cpp)
target_include_directories(kdem_config PUBLIC ${CMAKE_SOURCE_DIR}/src ${TOMLPP_INCLUDE_DIR})
target_compile_options(kdem_config PRIVATE -Wall -Wextra)

# Least-squares fits and the hopper theory (Eigen): host code without Kokkos, compiled by the host
# compiler in a CUDA build too (under nvcc, Eigen's host-only solvers draw warnings about __host__
# calls from its __host__ __device__ functions).
add_library(kdem_fits
  src/kdem/flow_fit.cpp
  src/kdem/field_fits.cpp
  src/kdem/hopper_theory.cpp
  src/kdem/beverloo_fit.cpp)
target_include_directories(kdem_fits PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(kdem_fits PRIVATE Eigen3::Eigen)
target_compile_options(kdem_fits PRIVATE -Wall -Wextra)
if(KDEM_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # Eigen's AVX-512 code trips GCC 12's false maybe-uninitialized warning on _mm512_undefined_pd
  # inside its own intrinsic headers (GCC bug 105593, fixed in later releases).
  target_compile_options(kdem_fits PRIVATE -Wno-maybe-uninitialized)
endif()

add_library(kdem_core
  src/kdem/h5_output.cpp
  src/kdem/xdmf.cpp
  src/kdem/scene.cpp
  src/kdem/simulation.cpp
  src/kdem/engine_checkpoint.cpp
  src/kdem/run_checkpoint.cpp
  src/kdem/runner.cpp
  src/kdem/hopper_geometry.cpp
  src/kdem/hopper_fill.cpp
  src/kdem/hopper_protocol.cpp
  src/kdem/replica_checkpoint.cpp
  src/kdem/hopper_study.cpp
  src/kdem/child_processes.cpp
  src/kdem/hopper_sweep.cpp
  src/kdem/interrupt.cpp
  src/kdem/polar_fields.cpp
  src/kdem/hopper_fields.cpp
  src/kdem/hopper_analysis.cpp)
target_include_directories(kdem_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(kdem_core PUBLIC kdem_kernels kdem_config kdem_fits)
target_compile_definitions(kdem_core PRIVATE KDEM_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
target_link_libraries(kdem_core PRIVATE HDF5::HDF5)  # hdf5.h stays out of kdem headers
target_compile_options(kdem_core PRIVATE -Wall -Wextra)
# sqrt without errno handling: same results, no branch to libm in the contact loop.
target_compile_options(kdem_kernels INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno>)

add_executable(kdem apps/kdem.cpp)
target_include_directories(kdem PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(kdem PRIVATE kdem_core)

if(KDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KDEM_BUILD_PERF)
  add_subdirectory(perf)
endif()
