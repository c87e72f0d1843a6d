#pragma once
// A small POD 3-vector for device code. Eigen stays on the host; kernels use this.
#include <Kokkos_Core.hpp>

namespace kdem {

struct Vec3 {
  double x, y, z;
};

KOKKOS_INLINE_FUNCTION Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
KOKKOS_INLINE_FUNCTION Vec3& operator+=(Vec3& a, const Vec3& b) { a.x += b.x; a.y += b.y; a.z += b.z; return a; }
KOKKOS_INLINE_FUNCTION Vec3& operator-=(Vec3& a, const Vec3& b) { a.x -= b.x; a.y -= b.y; a.z -= b.z; return a; }
KOKKOS_INLINE_FUNCTION double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KOKKOS_INLINE_FUNCTION Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Row i of an (n x 3) View as a Vec3, and the reverse.
template <class View>
KOKKOS_INLINE_FUNCTION Vec3 load3(const View& v, int i) { return {v(i, 0), v(i, 1), v(i, 2)}; }
template <class View>
KOKKOS_INLINE_FUNCTION void store3(const View& v, int i, const Vec3& a) { v(i, 0) = a.x; v(i, 1) = a.y; v(i, 2) = a.z; }

}  // namespace kdem
