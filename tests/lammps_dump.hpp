#pragma once
// LAMMPS golden dumps (CSV: id,radius,mass,x,y,z,vx,vy,vz,wx,wy,wz at %.17g) and their comparison
// with a kdem state, shared by the parity tests.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "kdem/box.hpp"
#include "kdem/particles.hpp"

namespace kdem::test {

struct Row {
  double radius, mass, x[3], v[3], w[3];
};

inline std::map<int, Row> read_dump(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "id,radius,mass,x,y,z,vx,vy,vz,wx,wy,wz");
  std::map<int, Row> rows;
  while (std::getline(in, line)) {
    int id;
    Row r;
    const int got = std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &id, &r.radius, &r.mass,
                                &r.x[0], &r.x[1], &r.x[2], &r.v[0], &r.v[1], &r.v[2], &r.w[0], &r.w[1], &r.w[2]);
    REQUIRE(got == 12);
    rows[id] = r;
  }
  return rows;
}

struct Deviation {
  double x, v, w;  // max |kdem - LAMMPS| over particles and components, over the field's largest magnitude
};

inline Deviation compare(const HostParticles& h, const std::map<int, Row>& ref, const Box& box) {
  double dx = 0, dv = 0, dw = 0, sx = 0, sv = 0, sw = 0;
  REQUIRE(static_cast<size_t>(h.n) == ref.size());
  for (int i = 0; i < h.n; ++i) {
    const Row& r = ref.at(h.id(i));
    Vec3 d = {h.x(i, 0) - r.x[0], h.x(i, 1) - r.x[1], h.x(i, 2) - r.x[2]};
    d = box.minimum_image(d);  // LAMMPS wraps z at its rebuilds, kdem never does
    const double dd[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a) {
      dx = std::max(dx, std::fabs(dd[a]));
      dv = std::max(dv, std::fabs(h.v(i, a) - r.v[a]));
      dw = std::max(dw, std::fabs(h.omega(i, a) - r.w[a]));
      sx = std::max(sx, std::fabs(r.x[a]));
      sv = std::max(sv, std::fabs(r.v[a]));
      sw = std::max(sw, std::fabs(r.w[a]));
    }
  }
  return {dx / sx, dv / sv, dw / sw};
}

}  // namespace kdem::test
