// Catch2 main for test programs that need no Kokkos (the config layer).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
