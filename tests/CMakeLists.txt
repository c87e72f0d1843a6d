find_path(CATCH2_INCLUDE_DIR catch2/catch.hpp REQUIRED)
set(KDEM_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
configure_file(test_data_dir.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/test_data_dir.hpp @ONLY)

# The golden scenes' scene.toml reader: toml++, so built without Kokkos (see kdem_config).
add_library(kdem_test_golden STATIC golden_scene.cpp)
target_include_directories(kdem_test_golden PRIVATE ${TOMLPP_INCLUDE_DIR})

# Config errors and TOML round trips: host code only, a test program without Kokkos.
add_executable(kdem_config_tests test_main_host.cpp test_config_errors.cpp)
target_include_directories(kdem_config_tests PRIVATE ${CATCH2_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
                                                    ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(kdem_config_tests PRIVATE kdem_config)
add_test(NAME config_tests COMMAND kdem_config_tests --order decl)

add_executable(kdem_tests
  test_main.cpp
  test_h5_output.cpp
  test_hopper.cpp
  test_hopper_fields.cpp
  test_hopper_theory.cpp
  test_field_fits.cpp
  test_neighbor_list.cpp
  test_group_sort.cpp
  test_pair_batched.cpp
  test_collisions.cpp
  test_incline.cpp
  test_rebuild_invariance.cpp
  test_lammps_parity.cpp
  test_engine_features.cpp
  test_run_resume.cpp
  test_hopper_sweep.cpp
  test_child_processes.cpp
  test_engine_state.cpp
  test_lammps_hopper_parity.cpp
  test_stability.cpp
  test_wall_balanced_blocks.cpp
  test_sweep_schedule.cpp
  test_slab_coloring.cpp
  test_colored_sweep.cpp
  test_contact_list.cpp
  test_walls_lanes.cpp)
target_include_directories(kdem_tests PRIVATE ${CATCH2_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(kdem_tests PRIVATE kdem_core kdem_test_golden)
target_link_libraries(kdem_tests PRIVATE HDF5::HDF5)  # test_h5_output reads files back with the C API

# Every test runs on the OpenMP backend with 1 and with 2 threads, so races show up.
foreach(threads 1 2)
  add_test(NAME unit_threads${threads} COMMAND kdem_tests --order decl)
  set_tests_properties(unit_threads${threads} PROPERTIES
    ENVIRONMENT "OMP_NUM_THREADS=${threads};OMP_PROC_BIND=false")
endforeach()

# End-to-end: the kdem executable with 1 and 2 threads gives byte-identical output.
add_test(NAME run_thread_determinism
  COMMAND ${CMAKE_COMMAND} -DKDEM=$<TARGET_FILE:kdem> -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/determinism -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/thread_determinism.cmake)
# The same on an axis of 20 periodic slabs, where the slab coloring has a remainder.
add_test(NAME run_thread_determinism_periodic
  COMMAND ${CMAKE_COMMAND} -DKDEM=$<TARGET_FILE:kdem> -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism_periodic.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/determinism_periodic -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/thread_determinism.cmake)
add_test(NAME cli_exit_status
  COMMAND ${CMAKE_COMMAND} -DKDEM=$<TARGET_FILE:kdem> -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism.toml
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/exit_status.cmake)
set_tests_properties(run_thread_determinism run_thread_determinism_periodic cli_exit_status PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")

# kernels/ depends on Kokkos alone: no host-library headers may be included there.
add_test(NAME kernels_depend_on_kokkos_only
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/kernels -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/kernel_includes.cmake)

# End-to-end hopper study: output files and keys, and a clean Ctrl-C.
add_test(NAME hopper_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hopper_run.sh $<TARGET_FILE:kdem>
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/hopper_tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/hopper_run)
set_tests_properties(hopper_run PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")

# scripts/hopper-phase-rates on progress lines of known wall times, and its refusals.
add_test(NAME hopper_phase_rates
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hopper_phase_rates.sh ${CMAKE_SOURCE_DIR}/scripts/hopper-phase-rates)

# End-to-end parametric sweep: cases, tables, reuse of complete cases, the Beverloo fit.
add_test(NAME hopper_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hopper_sweep.sh $<TARGET_FILE:kdem>
          ${CMAKE_CURRENT_SOURCE_DIR}/cli/hopper_tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/hopper_sweep)
set_tests_properties(hopper_sweep PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")

# Opt-in (-DKDEM_FUZZ=ON; needs clang, which scripts/fuzz-config installs from Debian if missing):
# libFuzzer on the config loader for a bounded number of inputs.
option(KDEM_FUZZ "Register the config-loader fuzzer (scripts/fuzz-config) as the ctest fuzz_config" OFF)
if(KDEM_FUZZ)
  add_test(NAME fuzz_config COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz-config 100000 ${CMAKE_BINARY_DIR}/fuzz)
endif()
