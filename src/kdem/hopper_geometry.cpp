#include "kdem/hopper_geometry.hpp"

#include <cmath>
#include <stdexcept>

namespace kdem {

HopperGeometry::HopperGeometry(double D, double theta_w_rad, double h0, double h_m, double b)
    : orifice_width(D), theta_w(theta_w_rad), height(h0), below_exit(h_m), thickness(b) {
  if (!(D > 0 && theta_w > 0 && theta_w < M_PI / 2 && h0 > 0 && h_m > 0 && b > 0))
    throw std::invalid_argument("hopper geometry: D, h0, h_m, b must be > 0 and 0 < theta_w < 90 deg");
  r0 = D / (2.0 * std::sin(theta_w));
  y_exit = r0 * std::cos(theta_w);
  top_width = D + 2.0 * h0 * std::tan(theta_w);
  r_top = r0 + h0 / std::cos(theta_w);
}

Vec3 HopperGeometry::left_direction() const { return {-std::sin(theta_w), std::cos(theta_w), 0.0}; }
Vec3 HopperGeometry::right_direction() const { return {std::sin(theta_w), std::cos(theta_w), 0.0}; }
Vec3 HopperGeometry::left_normal() const { return {std::cos(theta_w), std::sin(theta_w), 0.0}; }
Vec3 HopperGeometry::right_normal() const { return {-std::cos(theta_w), std::sin(theta_w), 0.0}; }

std::vector<PlaneWall> HopperGeometry::make_walls(const HookeParams& wall_contact) const {
  std::vector<PlaneWall> walls(5);
  const Vec3 apex = {0.0, 0.0, 0.0};
  // Side walls: strips through the apex, from the exit (s = r0) to the top (s = r_top).
  walls[kLeftWall] = PlaneWall{apex, left_normal(), 1, left_direction(), r0, r_top, wall_contact, 1};
  walls[kRightWall] = PlaneWall{apex, right_normal(), 1, right_direction(), r0, r_top, wall_contact, 1};
  // Gate: a plate in the exit plane twice the orifice wide, so it reaches under the walls' lower
  // edges and leaves no gap at the corners.
  walls[kGate] = PlaneWall{{0.0, y_exit, 0.0}, {0.0, 1.0, 0.0}, 1, {1.0, 0.0, 0.0}, -orifice_width, orifice_width,
                           wall_contact, 1};
  // Rims: x = -+w0/2 facing in, from the top of the walls (s = y, h0 above the exit) to 4 h0 above
  // the exit, above the highest fill site (3 h0).
  const double y_top = y_exit + height;
  walls[kLeftRim] = PlaneWall{{-0.5 * top_width, 0.0, 0.0}, {1.0, 0.0, 0.0}, 1, {0.0, 1.0, 0.0}, y_top,
                              y_exit + 4.0 * height, wall_contact, 1};
  walls[kRightRim] = PlaneWall{{0.5 * top_width, 0.0, 0.0}, {-1.0, 0.0, 0.0}, 1, {0.0, 1.0, 0.0}, y_top,
                               y_exit + 4.0 * height, wall_contact, 1};
  return walls;
}

double HopperGeometry::radius(double x, double y) { return std::sqrt(x * x + y * y); }
double HopperGeometry::angle(double x, double y) { return std::atan2(x, y); }

double HopperGeometry::area_below_arc(double R) const {
  return theta_w * R * R - r0 * r0 * std::sin(theta_w) * std::cos(theta_w);
}

double HopperGeometry::arc_radius_for_area(double A) const {
  return std::sqrt((A + r0 * r0 * std::sin(theta_w) * std::cos(theta_w)) / theta_w);
}

bool HopperGeometry::inside(double x, double y, double clearance) const {
  const Vec3 p = {x, y, 0.0};
  return dot(p, left_normal()) > clearance && dot(p, right_normal()) > clearance && y > y_exit + clearance;
}

Box HopperGeometry::box(double y_top, double side_margin, double bottom_margin) const {
  Box b{};
  b.lo[0] = -0.5 * top_width - side_margin;
  b.hi[0] = 0.5 * top_width + side_margin;
  b.lo[1] = removal_y() - bottom_margin;
  b.hi[1] = y_top;
  b.lo[2] = 0.0;
  b.hi[2] = thickness;
  b.periodic[0] = b.periodic[1] = false;
  b.periodic[2] = true;
  return b;
}

}  // namespace kdem
