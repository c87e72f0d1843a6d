#pragma once
// A seeded generator whose stream is fixed by this code alone (std:: distributions are not
// specified bit-for-bit across standard libraries, so runs would not reproduce between machines).
#include <cstdint>

namespace kdem {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  // splitmix64
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  uint64_t state() const { return state_; }

 private:
  uint64_t state_;
};

}  // namespace kdem
