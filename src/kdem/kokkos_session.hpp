#pragma once
// Kokkos initialisation with an optional thread count, for Kokkos 3.4 and 4.x alike.
#include <Kokkos_Core.hpp>

namespace kdem {

class KokkosSession {
 public:
  explicit KokkosSession(int threads) {
#if KOKKOS_VERSION >= 40000
    Kokkos::InitializationSettings s;
    if (threads > 0) s.set_num_threads(threads);
    Kokkos::initialize(s);
#else
    Kokkos::InitArguments a;
    if (threads > 0) a.num_threads = threads;
    Kokkos::initialize(a);
#endif
  }
  ~KokkosSession() { Kokkos::finalize(); }
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;
};

}  // namespace kdem
