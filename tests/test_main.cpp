// Catch2 main that brings Kokkos up once for the whole suite. The thread count comes from
// OMP_NUM_THREADS, which ctest sets to 1 and 2 for the two registrations of each test.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "kdem/kokkos_session.hpp"

int main(int argc, char** argv) {
  kdem::KokkosSession kokkos(0);
  return Catch::Session().run(argc, argv);
}
