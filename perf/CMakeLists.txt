find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_executable(kdem_bench_bed bench_bed.cpp)
target_include_directories(kdem_bench_bed PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(kdem_bench_bed PRIVATE kdem_core)

# Benchmarks never rot: each also runs as a tiny ctest.
if(KDEM_BUILD_TESTS)
  add_test(NAME bench_bed_tiny COMMAND kdem_bench_bed --particles 400 --cell-particles 200 --cell-width 0.6
                                        --settle-steps 500 --steps 20)
  set_tests_properties(bench_bed_tiny PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
endif()

add_executable(kdem_stability stability.cpp)
target_include_directories(kdem_stability PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(kdem_stability PRIVATE kdem_core)
if(KDEM_BUILD_TESTS)
  add_test(NAME stability_tiny COMMAND kdem_stability --quick)
  set_tests_properties(stability_tiny PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
endif()

add_executable(kdem_bench_kernels bench_kernels.cpp)
target_include_directories(kdem_bench_kernels PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(kdem_bench_kernels PRIVATE kdem_core)
if(KDEM_BUILD_TESTS)
  add_test(NAME bench_kernels_tiny COMMAND kdem_bench_kernels --particles 400 --cell-particles 200 --cell-width 0.6
                                            --settle-steps 500 --reps 3 --stream-elements 100000)
  set_tests_properties(bench_kernels_tiny PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
endif()

add_executable(kdem_accuracy_vs_cost accuracy_vs_cost.cpp)
target_include_directories(kdem_accuracy_vs_cost PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(kdem_accuracy_vs_cost PRIVATE kdem_core)
if(KDEM_BUILD_TESTS)
  add_test(NAME accuracy_vs_cost_tiny COMMAND kdem_accuracy_vs_cost --quick)
  set_tests_properties(accuracy_vs_cost_tiny PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false")
endif()
