#pragma once
// Fixed-width SIMD lanes of doubles for CPU kernels (GCC/Clang vector extensions): W lanes per
// register: W = 8 where AVX-512 is enabled, W = 4 with AVX, else W = 2 (SSE2, every x86-64). On
// this project's AMD EPYC (CPU family 26, Zen 5) W = 8 made the colored sweep 12-13 % faster than
// W = 4 on the 63k bed (docs/performance.md). Lane arithmetic is IEEE
// per lane, so a kernel written on lanes gives the bits of the same scalar expressions.
// Host code only: included where KDEM_CPU_LANES (kdem/types.hpp) is set, never in a device build.
#include <immintrin.h>

#include <cstring>

namespace kdem::lanes {

#if defined(__AVX512F__)
constexpr int W = 8;
typedef double D __attribute__((vector_size(64)));
typedef long long M __attribute__((vector_size(64)));
// The masked form with every lane selected: GCC 12's _mm512_sqrt_pd warns on its undefined source.
inline D sqrt(D a) { return (D)_mm512_mask_sqrt_pd((__m512d)a, (__mmask8)0xff, (__m512d)a); }
#elif defined(__AVX__)
constexpr int W = 4;
typedef double D __attribute__((vector_size(32)));
typedef long long M __attribute__((vector_size(32)));
inline D sqrt(D a) { return (D)_mm256_sqrt_pd((__m256d)a); }
#else
constexpr int W = 2;
typedef double D __attribute__((vector_size(16)));
typedef long long M __attribute__((vector_size(16)));
inline D sqrt(D a) { return (D)_mm_sqrt_pd((__m128d)a); }
#endif

inline D broadcast(double s) { return D{} + s; }
// W consecutive doubles from a + k, and back (unaligned; memcpy compiles to one vector move).
inline D load(const double* a, int k) {
  D v;
  std::memcpy(&v, a + k, sizeof v);
  return v;
}
inline void store(double* a, int k, D v) { std::memcpy(a + k, &v, sizeof v); }
// |a| by clearing the sign bit, as fabs does (a select on a < 0 would keep -0.0).
inline D abs(D a) { return (D)((M)a & (M{} + 0x7fffffffffffffffLL)); }

// Lane masks: the results of comparisons, as C compares doubles (a != b holds where either is NaN,
// a > b does not). On AVX-512 they are the k-registers the compare writes: a mask held as a vector
// of longs made GCC 12 combine the lanes one by one through general registers, 60-odd
// instructions per 8 contacts (docs/performance.md).
#if defined(__AVX512F__)
typedef __mmask8 Mask;
inline Mask not_equal(D a, D b) { return _mm512_cmp_pd_mask((__m512d)a, (__m512d)b, _CMP_NEQ_UQ); }
inline Mask greater(D a, D b) { return _mm512_cmp_pd_mask((__m512d)a, (__m512d)b, _CMP_GT_OQ); }
inline Mask both(Mask a, Mask b) { return static_cast<Mask>(a & b); }
// a where m is set, else b.
inline D select(Mask m, D a, D b) { return (D)_mm512_mask_blend_pd(m, (__m512d)b, (__m512d)a); }
#else
typedef M Mask;
inline Mask not_equal(D a, D b) { return a != b; }
inline Mask greater(D a, D b) { return a > b; }
inline Mask both(Mask a, Mask b) { return a & b; }
inline D select(Mask m, D a, D b) { return m ? a : b; }
#endif

struct V3 {
  D x, y, z;
};
inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(D s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline D dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline V3 select(Mask m, const V3& a, const V3& b) { return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)}; }

}  // namespace kdem::lanes
