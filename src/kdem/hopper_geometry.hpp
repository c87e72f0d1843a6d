#pragma once
// The wedge hopper of ../shared/docs/hopper-study.md §3 in kdem's frame: apex at the origin, y up,
// z periodic over [0, b]. Two finite side walls through the apex at ±theta_w from the vertical run
// from the exit plane (distance r0 along the wall) to the top (h0 above the exit); a gate closes the
// orifice in the exit plane; particles that fall h_m below the exit leave the simulation.
#include <vector>

#include "kdem/box.hpp"
#include "kdem/contact_hooke_history.hpp"
#include "kdem/walls.hpp"

namespace kdem {

struct HopperGeometry {
  double orifice_width = 0;  // D
  double theta_w = 0;        // [rad]
  double height = 0;         // h0 above the exit
  double below_exit = 0;     // h_m
  double thickness = 0;      // b
  double r0 = 0;             // apex to exit along a wall: D / (2 sin theta_w)
  double y_exit = 0;         // r0 cos theta_w
  double top_width = 0;      // w0 = D + 2 h0 tan theta_w
  double r_top = 0;          // apex to the top of a wall along it

  HopperGeometry(double D, double theta_w_rad, double h0, double h_m, double b);

  // Indices of the walls make_walls returns. The rims are vertical strips from the top of each side
  // wall up to 4 h0 above the exit: the loose fill may stand above the walls (hopper_fill.hpp), and
  // they keep a particle that splashes sideways there from falling outside the hopper. Below the
  // top of the walls they touch nothing.
  static constexpr int kLeftWall = 0, kRightWall = 1, kGate = 2, kLeftRim = 3, kRightRim = 4;
  std::vector<PlaneWall> make_walls(const HookeParams& wall_contact) const;

  // Unit inward normals of the side walls (pointing into the wedge) and their directions up the wall.
  Vec3 left_normal() const;
  Vec3 right_normal() const;
  Vec3 left_direction() const;
  Vec3 right_direction() const;

  // Distance from the apex in the x-y plane (the cylindrical r of §3) and the polar angle from the
  // vertical centreline (positive towards +x).
  static double radius(double x, double y);
  static double angle(double x, double y);
  // Area of the hopper above the exit plane and inside an arc of radius R about the apex (R >= r0):
  // the sector of half-angle theta_w less the triangle between the apex and the orifice.
  double area_below_arc(double R) const;
  // The arc radius whose area_below_arc is A (inverse of the above).
  double arc_radius_for_area(double A) const;
  // True when (x, y) lies inside the wedge with at least `clearance` to both side-wall planes and
  // above the exit plane by `clearance` (the extension of the wedge above the walls' top included).
  bool inside(double x, double y, double clearance) const;

  // The simulation box: x covers the top width with `side_margin` on each side, y from
  // `bottom_margin` below the removal plane to y_top, z periodic over [0, b].
  Box box(double y_top, double side_margin, double bottom_margin) const;
  // Particles below this plane are removed (discharged out of the domain).
  double removal_y() const { return y_exit - below_exit; }
};

}  // namespace kdem
