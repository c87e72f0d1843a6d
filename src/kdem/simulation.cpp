#include "kdem/simulation.hpp"

#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "kdem/health.hpp"
#include "kdem/integrate.hpp"
#include "kdem/integrate_joined.hpp"
#include "kdem/integrate_walls.hpp"
#include "kdem/pair_forces.hpp"
#include "kdem/particle_extent.hpp"
#include "kdem/particle_ops.hpp"

namespace kdem {

Simulation::Simulation(const EngineSettings& settings, const Particles& particles,
                       const std::vector<PlaneWall>& walls)
    : s_(settings), p_(particles), walls_host_(walls) {
  friction_ = s_.contact.mu > 0.0;
  for (const auto& w : walls_host_) wall_friction_ = wall_friction_ || w.contact.mu > 0.0;
  if (walls_host_.size() > 32) throw std::invalid_argument("at most 32 walls are supported");
  walls_ = WallView("walls", walls_host_.size());
  upload_walls();
  if (wall_friction_) wall_history_ = HistoryView("wall_history", p_.n, walls_host_.size());
  pair_kernel_ = s_.pair_kernel;
  if (pair_kernel_ == PairKernel::automatic)
    pair_kernel_ = Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? PairKernel::colored
                                                                                      : PairKernel::full_list;
  list_.skin = s_.skin;
  list_.capacity = s_.initial_neighbor_capacity;
  if (!(s_.contact_margin <= s_.skin)) {  // NaN too
    std::ostringstream m;
    m << "contact_margin = " << s_.contact_margin << " cm: must be at most the skin (" << s_.skin
      << " cm); < 0 picks skin / " << kContactMarginPerSkin << ", 0 turns the contact list off";
    throw std::invalid_argument(m.str());
  }
  contact_margin_ = s_.contact_margin < 0.0 ? s_.skin / kContactMarginPerSkin : s_.contact_margin;
#if !KDEM_CPU_LANES
  contact_margin_ = 0.0;  // the sweep pair by pair tests every pair of the Verlet list
#endif
  if (pair_kernel_ != PairKernel::colored) contact_margin_ = 0.0;
  refresh_max_radius();
  validate_geometry();
}

void Simulation::refresh_max_radius() { max_radius_ = kdem::max_radius(p_); }

void Simulation::validate_geometry() const {
  const double cutoff = 2.0 * max_radius_ + s_.skin;
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (!(s_.box.hi[a] > s_.box.lo[a])) {
      std::ostringstream m;
      m << "box: hi[" << axis[a] << "] = " << s_.box.hi[a] << " must exceed lo[" << axis[a] << "] = " << s_.box.lo[a];
      throw std::invalid_argument(m.str());
    }
    if (s_.box.periodic[a] && s_.box.length(a) < 2.0 * cutoff) {
      std::ostringstream m;
      m << "box: periodic length along " << axis[a] << " = " << s_.box.length(a)
        << " cm must be at least twice the neighbour cutoff (2 r_max + skin = " << cutoff << " cm), i.e. >= "
        << 2.0 * cutoff;
      throw std::invalid_argument(m.str());
    }
  }
}

void Simulation::set_wall_active(int wall, bool active) {
  healthy_at_step_ = -1;
  if (wall < 0 || wall >= static_cast<int>(walls_host_.size())) throw std::out_of_range("wall index out of range");
  walls_host_[wall].active = active ? 1 : 0;
  // A wall switched off forgets its contacts (the kernel also zeroes them on its next pass).
  if (!active && wall_history_.extent(0) > 0)
    Kokkos::deep_copy(Kokkos::subview(wall_history_, Kokkos::ALL, wall, Kokkos::ALL), 0.0);
  upload_walls();
}

void Simulation::upload_walls() {
  wall_candidates_stale_ = true;
  auto h = Kokkos::create_mirror_view(walls_);
  any_wall_active_ = false;
  for (size_t k = 0; k < walls_host_.size(); ++k) {
    h(k) = walls_host_[k];
    any_wall_active_ = any_wall_active_ || walls_host_[k].active;
  }
  Kokkos::deep_copy(walls_, h);
}

void Simulation::apply_order(const IntView& order) {
  healthy_at_step_ = -1;
  gather_particles(p_, order);
  if (wall_history_.extent(0) > 0) wall_history_ = gather_rows(wall_history_, order);
  if (list_.partner_ids.extent(0) > 0) gather_history_rows(list_, order);
  list_.neighbors = Int2View();  // indices are stale: the caller rebuilds
  list_.x_at_build = Vec3View();
}

// Positions are never wrapped into a periodic box (so nothing depends on rebuild timing), but pair
// images are stored in 10 bits per axis: a particle that has drifted more than 200 box lengths away is
// brought back by whole box lengths, which is exact physics and changes only round-off.
void Simulation::recenter_far_particles() {
  bool any_periodic = false;
  for (int a = 0; a < 3; ++a) any_periodic = any_periodic || s_.box.periodic[a];
  if (!any_periodic) return;
  if (max_periodic_drift(p_.x, p_.n, s_.box) < 200.0) return;
  wrap_periodic(p_.x, p_.n, s_.box);
}

void Simulation::rebuild_neighbors(bool reorder) {
  Kokkos::Timer timer;
  recenter_far_particles();
  if (reorder) {
    const double cutoff = 2.0 * max_radius_ + s_.skin;
    cells_.build(p_, s_.box, make_cell_grid(s_.box, cutoff, 2L * p_.n + 1024));
    apply_order(cells_.sorted);
  }
  build_list();
  if (profile_) {
    Kokkos::fence();
    times_.neighbor += timer.seconds();
  }
}

void Simulation::build_list() {
  const double cutoff = 2.0 * max_radius_ + s_.skin;
  const CellGrid grid = make_cell_grid(s_.box, cutoff, 2L * p_.n + 1024);
  cells_.build(p_, s_.box, grid);
  build_neighbor_list(list_, p_, s_.box, cells_, friction_);
  contacts_.current = false;
  wall_candidates_stale_ = true;
  if (pair_kernel_ == PairKernel::colored &&
      (grid.slabs() != colored_slabs_ || grid.slab_axis() != colored_axis_)) {
    coloring_ = color_slabs(grid.slabs(), s_.box.periodic[grid.slab_axis()]);
    colored_slabs_ = grid.slabs();
    colored_axis_ = grid.slab_axis();
  }
}

void Simulation::compute_forces(bool update_history, ForceStart start, bool with_walls,
                                const ContactList* contacts) {
  Kokkos::Timer timer;
  if (pair_kernel_ == PairKernel::colored) {
    if (friction_)
      compute_pair_forces_colored<true>(p_, s_.box, list_, cells_, coloring_, s_.contact, s_.gravity, s_.dt,
                                        update_history, start, &gather_, contacts);
    else
      compute_pair_forces_colored<false>(p_, s_.box, list_, cells_, coloring_, s_.contact, s_.gravity, s_.dt,
                                         update_history, start, &gather_, contacts);
  } else if (friction_) {
    compute_pair_forces<true>(p_, s_.box, list_, s_.contact, s_.gravity, s_.dt, update_history);
  } else {
    compute_pair_forces<false>(p_, s_.box, list_, s_.contact, s_.gravity, s_.dt, update_history);
  }
  if (profile_) {
    Kokkos::fence();
    times_.pair += timer.seconds();
    timer.reset();
  }
  // Without particle friction the pair kernels leave torque alone, but frictional walls add to it
  // and rotation is integrated: it must start from zero every time, as the forces do.
  if (!friction_ && wall_friction_ && start == ForceStart::reset) Kokkos::deep_copy(p_.torque, 0.0);
  if (any_wall_active_ && with_walls) {
    const int nw = refresh_wall_candidates();
    if (wall_friction_)
      add_wall_forces<true>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, update_history);
    else
      add_wall_forces<false>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, update_history);
    if (profile_) {
      Kokkos::fence();
      times_.wall += timer.seconds();
    }
  }
}

int Simulation::refresh_wall_candidates() {
  const int nw = static_cast<int>(walls_host_.size());
  if (wall_candidates_stale_) {
    find_wall_candidates(p_, walls_, nw, s_.skin, wall_candidates_);
    wall_candidates_stale_ = false;
  }
  return nw;
}

void Simulation::contact_virial(const VirialView& W) {
  if (list_.neighbors.extent(0) == 0 || list_.x_at_build.extent(0) == 0) rebuild_neighbors(false);
  if (friction_)
    pair_contact_virial<true>(p_, s_.box, list_, s_.contact, s_.dt, W);
  else
    pair_contact_virial<false>(p_, s_.box, list_, s_.contact, s_.dt, W);
  if (!any_wall_active_) return;
  const int nw = refresh_wall_candidates();
  if (wall_friction_)
    add_wall_contact_virial<true>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, W);
  else
    add_wall_contact_virial<false>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, W);
}

void Simulation::setup() {
  rebuild_neighbors(s_.reorder_every > 0);
  compute_forces(false);
}

void Simulation::evaluate_forces() { compute_forces(false); }

// Unless kernels are timed one by one, the force reset rides in the first half step (for the
// colored sweep, which adds into f) and the wall pass in the second: two passes over the particles
// and two parallel regions fewer per step, with the same bits.
bool Simulation::fused_passes() const { return !profile_; }

bool Simulation::reset_in_first_half() const {
  return fused_passes() && pair_kernel_ == PairKernel::colored;
}

bool Simulation::walls_in_second_half() const { return fused_passes() && any_wall_active_; }

double Simulation::first_half_step() {
  const bool rotation = friction_ || wall_friction_;
  const bool reset = reset_in_first_half();
  Kokkos::Timer timer;
  const DisplacementRefs x_ref = displacement_refs();
  const double max_d2 = rotation ? (reset ? initial_integrate<true, true>(p_, s_.dt, x_ref, s_.gravity)
                                          : initial_integrate<true>(p_, s_.dt, x_ref))
                                 : (reset ? initial_integrate<false, true>(p_, s_.dt, x_ref, s_.gravity)
                                          : initial_integrate<false>(p_, s_.dt, x_ref));
  if (profile_) times_.integrate += timer.seconds();  // the reduction already synchronised
  return max_d2;
}

DisplacementRefs Simulation::displacement_refs() {
  measured_with_contacts_ = contact_margin_ > 0.0 && contacts_.current;
  if (!measured_with_contacts_) return DisplacementRefs(list_.x_at_build);
  // contact_scale |x - contacts|^2 exceeds (skin / 2)^2 where |x - contacts| exceeds margin / 2.
  const double scale = (s_.skin / contact_margin_) * (s_.skin / contact_margin_);
  return DisplacementRefs(list_.x_at_build, contacts_.x_ref, scale);
}

void Simulation::rebuild_if_drifted(double measure) {
  const double half_skin = 0.5 * s_.skin;
  if (!(measure > half_skin * half_skin)) return;
  // The Verlet list's own displacement, where the measure may be the contact list's: the same value
  // as the drift's, so the Verlet list is rebuilt exactly where it would be without a contact list.
  const double max_disp_sq = measured_with_contacts_ ? max_displacement_sq(p_, list_.x_at_build) : measure;
  if (max_disp_sq > half_skin * half_skin) {
    const bool reorder = s_.reorder_every > 0 && (list_.builds % s_.reorder_every) == 0;
    rebuild_neighbors(reorder);  // permutes f and torque with the particles: a reset stays a reset
  }
  contacts_.current = false;  // a particle moved half the contact margin (or the list was rebuilt)
}

const ContactList* Simulation::contacts_for_forces() {
  if (contact_margin_ <= 0.0) return nullptr;
  if (!contacts_.current) {
    Kokkos::Timer timer;
    refresh_contact_list(contacts_, p_, s_.box, list_, contact_margin_);
    if (profile_) {
      Kokkos::fence();
      times_.neighbor += timer.seconds();
    }
  }
  return &contacts_;
}

void Simulation::forces_after_drift(double max_disp_sq) {
  rebuild_if_drifted(max_disp_sq);
  const ContactList* contacts = contacts_for_forces();
  const ForceStart start = reset_in_first_half() ? ForceStart::already_reset : ForceStart::reset;
  compute_forces(true, start, !walls_in_second_half(), contacts);
}

void Simulation::second_half_step() {
  const bool rotation = friction_ || wall_friction_;
  Kokkos::Timer timer;
  if (walls_in_second_half()) {
    const int nw = refresh_wall_candidates();
    if (wall_friction_)
      add_wall_forces_and_final_integrate<true, true>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, true);
    else if (rotation)
      add_wall_forces_and_final_integrate<true, false>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, true);
    else
      add_wall_forces_and_final_integrate<false, false>(p_, walls_, nw, wall_candidates_, wall_history_, s_.dt, true);
  } else if (rotation) {
    final_integrate<true>(p_, s_.dt);
  } else {
    final_integrate<false>(p_, s_.dt);
  }
  if (profile_) {
    Kokkos::fence();
    times_.integrate += timer.seconds();
  }
}

template <class SeamOfKind>
double Simulation::with_seam_kind(bool with_walls, const SeamOfKind& seam) const {
  if (with_walls && wall_friction_) return seam(std::true_type{}, std::true_type{});
  if (friction_ || wall_friction_) return seam(std::true_type{}, std::false_type{});
  return seam(std::false_type{}, std::false_type{});
}

double Simulation::second_half_and_next_first_half() {
  const bool with_walls = walls_in_second_half();
  const int nw = with_walls ? refresh_wall_candidates() : 0;
  return with_seam_kind(with_walls, [&](auto rotation, auto wall_friction) {
    return finish_step_and_start_next<decltype(rotation)::value, decltype(wall_friction)::value>(
        p_, with_walls, walls_, nw, wall_candidates_, wall_history_, s_.dt, displacement_refs(), reset_in_first_half(),
        s_.gravity);
  });
}

// The colored sweep on lanes runs the seam in the sweep's parallel region, after its last color
// (colored_sweep.hpp): one region per step instead of two; an extra region cost 6-7 us on the
// 2-core development machine, where the CPU hopper's step takes 100-150 us. The same operations on
// each particle in the same order as forces_after_drift then second_half_and_next_first_half, so
// the same bits.
double Simulation::forces_and_seam(double max_disp_sq) {
#if KDEM_CPU_LANES
  if (pair_kernel_ == PairKernel::colored) {
    rebuild_if_drifted(max_disp_sq);
    const ContactList* contacts = contacts_for_forces();
    const bool with_walls = walls_in_second_half();
    const int nw = with_walls ? refresh_wall_candidates() : 0;
    const ForceStart start = reset_in_first_half() ? ForceStart::already_reset : ForceStart::reset;
    return with_seam_kind(with_walls, [&](auto rotation, auto wall_friction) {
      return sweep_then_seam<decltype(rotation)::value, decltype(wall_friction)::value>(with_walls, nw, start,
                                                                                         contacts);
    });
  }
#endif
  forces_after_drift(max_disp_sq);
  return second_half_and_next_first_half();
}

template <bool Rotation, bool WallFriction>
double Simulation::sweep_then_seam(bool with_walls, int nwalls, ForceStart start, const ContactList* contacts) {
#if KDEM_CPU_LANES
  const SeamBlocks<Rotation, WallFriction> seam(p_, with_walls, walls_, nwalls, wall_candidates_, wall_history_, s_.dt,
                                                displacement_refs(), reset_in_first_half(), s_.gravity);
  if constexpr (Rotation) {  // particle friction turns them: without rotation there is none
    if (friction_)
      return compute_pair_forces_colored_batched_then<true>(p_, s_.box, list_, cells_, coloring_, s_.contact, s_.gravity,
                                                            s_.dt, true, start, &gather_, contacts, seam);
  }
  return compute_pair_forces_colored_batched_then<false>(p_, s_.box, list_, cells_, coloring_, s_.contact, s_.gravity,
                                                         s_.dt, true, start, &gather_, contacts, seam);
#else
  (void)with_walls, (void)nwalls, (void)start, (void)contacts;
  throw std::logic_error("sweep_then_seam: the colored sweep on lanes is not built for this backend");
#endif
}

void Simulation::step() {
  forces_after_drift(first_half_step());
  second_half_step();
  ++step_;
  if (s_.health_every > 0 && step_ % s_.health_every == 0) check_health();
}

// Steps in runs that end where a health check is due. Inside a run, the second half of each step
// and the first half of the next share one pass (integrate_joined.hpp): the same operations on each
// particle in the same order, so the same bits as step() after step(); with the colored sweep on
// lanes, that pass runs in the sweep's parallel region (forces_and_seam). Timed kernel by kernel
// (profiling), the halves stay apart.
void Simulation::run(long steps) {
  if (!fused_passes()) {
    for (long k = 0; k < steps; ++k) step();
    return;
  }
  while (steps > 0) {
    long joined = steps;
    if (s_.health_every > 0) joined = std::min<long>(joined, s_.health_every - step_ % s_.health_every);
    double max_d2 = first_half_step();
    for (long k = 1; k < joined; ++k) {
      max_d2 = forces_and_seam(max_d2);
      ++step_;
    }
    forces_after_drift(max_d2);
    second_half_step();
    ++step_;
    steps -= joined;
    if (s_.health_every > 0 && step_ % s_.health_every == 0) check_health();
  }
}

void Simulation::permute(const IntView& order) {
  if (static_cast<int>(order.extent(0)) != p_.n) throw std::invalid_argument("permute: order has the wrong length");
  apply_order(order);
  rebuild_neighbors(false);
}

void Simulation::remove_particles(const IntView& keep) {
  apply_order(kept_indices(keep));
  refresh_max_radius();
  rebuild_neighbors(false);
}

void Simulation::insert_particles(const HostParticles& added) {
  healthy_at_step_ = -1;
  HostParticles all = to_host(p_);
  const int n0 = all.n, n1 = all.n + added.n;
  HostParticles merged = make_host_particles(n1);
  for (int i = 0; i < n1; ++i) {
    const HostParticles& src = i < n0 ? all : added;
    const int k = i < n0 ? i : i - n0;
    merged.id(i) = src.id(k);
    merged.radius(i) = src.radius(k);
    merged.mass(i) = src.mass(k);
    for (int a = 0; a < 3; ++a) {
      merged.x(i, a) = src.x(k, a);
      merged.v(i, a) = src.v(k, a);
      merged.omega(i, a) = src.omega(k, a);
      merged.f(i, a) = src.f(k, a);
      merged.torque(i, a) = src.torque(k, a);
    }
  }
  // Existing rows keep their history; new rows start empty.
  IntView order("insert_order", n1);
  Kokkos::parallel_for(
      "kdem::insert_order", Kokkos::RangePolicy<ExecSpace>(0, n1),
      KOKKOS_LAMBDA(int i) { order(i) = i < n0 ? i : -1; });
  if (wall_friction_) {
    HistoryView grown("wall_history", n1, walls_host_.size());  // new rows start without history
    if (n0 > 0) Kokkos::deep_copy(Kokkos::subview(grown, Kokkos::make_pair(0, n0), Kokkos::ALL, Kokkos::ALL), wall_history_);
    wall_history_ = grown;
  }
  if (list_.partner_ids.extent(0) > 0) gather_history_rows(list_, order);
  p_ = to_device(merged);
  list_.neighbors = Int2View();
  list_.x_at_build = Vec3View();
  refresh_max_radius();
  validate_geometry();
  rebuild_neighbors(false);
}

double Simulation::kinetic_energy() const {
  auto v = p_.v;
  auto omega = p_.omega;
  auto mass = p_.mass;
  auto radius = p_.radius;
  double ke = 0.0;
  Kokkos::parallel_reduce(
      "kdem::kinetic_energy", Kokkos::RangePolicy<ExecSpace>(0, p_.n),
      KOKKOS_LAMBDA(int i, double& sum) {
        const Vec3 vi = load3(v, i), wi = load3(omega, i);
        const double inertia = kSphereInertia * mass(i) * radius(i) * radius(i);
        sum += 0.5 * mass(i) * dot(vi, vi) + 0.5 * inertia * dot(wi, wi);
      },
      ke);
  return ke;
}

}  // namespace kdem

namespace kdem {

namespace {

// Row-major flat copies of rank-1 to rank-3 Views, indexed element by element so the order does
// not depend on the View's layout (LayoutRight on the host, LayoutLeft on CUDA).
template <class T, class View>
std::vector<T> flatten(const View& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<T> out;
  out.reserve(h.size());
  const size_t n0 = h.extent(0), n1 = View::rank > 1 ? h.extent(1) : 1, n2 = View::rank > 2 ? h.extent(2) : 1;
  for (size_t i = 0; i < n0; ++i)
    for (size_t j = 0; j < n1; ++j)
      for (size_t k = 0; k < n2; ++k) {
        if constexpr (View::rank == 1) out.push_back(h(i));
        else if constexpr (View::rank == 2) out.push_back(h(i, j));
        else out.push_back(h(i, j, k));
      }
  return out;
}

// The inverse: fills an allocated View from a row-major flat vector of exactly its size.
template <class View, class T>
void fill_view(const View& v, const std::vector<T>& flat, const char* what) {
  if (flat.size() != v.size()) {
    std::ostringstream m;
    m << "restore_state: " << what << " holds " << flat.size() << " values, " << v.size() << " expected";
    throw std::invalid_argument(m.str());
  }
  auto h = Kokkos::create_mirror_view(v);
  const size_t n0 = h.extent(0), n1 = View::rank > 1 ? h.extent(1) : 1, n2 = View::rank > 2 ? h.extent(2) : 1;
  size_t at = 0;
  for (size_t i = 0; i < n0; ++i)
    for (size_t j = 0; j < n1; ++j)
      for (size_t k = 0; k < n2; ++k) {
        if constexpr (View::rank == 1) h(i) = flat[at++];
        else if constexpr (View::rank == 2) h(i, j) = flat[at++];
        else h(i, j, k) = flat[at++];
      }
  Kokkos::deep_copy(v, h);
}

}  // namespace

EngineState Simulation::save_state() const {
  EngineState s;
  s.particles = to_host(p_);
  s.step = step_;
  s.walls = static_cast<int>(walls_host_.size());
  for (const PlaneWall& w : walls_host_) s.wall_active.push_back(w.active ? 1 : 0);
  if (list_.x_at_build.extent(0) == static_cast<size_t>(p_.n)) s.x_at_build = flatten<double>(list_.x_at_build);
  s.capacity = list_.capacity;
  s.builds = list_.builds;
  s.grow_events = list_.grow_events;
  if (list_.partner_ids.extent(0) == static_cast<size_t>(p_.n)) {
    s.count = flatten<int>(list_.count);
    s.partner_ids = flatten<int>(list_.partner_ids);
    // The file keeps one history row per particle (n x capacity x 3), each slot in its own
    // orientation: the owner's entry, and its negation in the partner's slot.
    const size_t cap = static_cast<size_t>(list_.capacity);
    s.history.assign(s.count.size() * cap * 3, 0.0);
    auto fo = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list_.first_owned);
    auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list_.owned_offset);
    auto hist = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list_.history);
    const bool indexed = list_.history_index.extent(0) == s.count.size();
    auto index = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list_.history_index);
    for (size_t i = 0; i < s.count.size(); ++i)
      for (int k = 0; k < s.count[i]; ++k) {
        const bool own = k >= fo(i);
        const int e = own ? owned_entry(off, fo, static_cast<int>(i), k) : (indexed ? index(i, k) : -1);
        if (e < 0) continue;
        for (int c = 0; c < 3; ++c) s.history[(i * cap + k) * 3 + c] = own ? hist(e, c) : -hist(e, c);
      }
    // Slots past a row's count are unused (never read, left uninitialised by the build): make them
    // canonical so that equal states compare and store equal.
    for (size_t i = 0; i < s.count.size(); ++i)
      for (size_t k = static_cast<size_t>(s.count[i]); k < cap; ++k) s.partner_ids[i * cap + k] = -1;
  }
  if (wall_history_.extent(0) > 0) s.wall_history = flatten<double>(wall_history_);
  return s;
}

void Simulation::restore_state(const EngineState& s) {
  healthy_at_step_ = -1;
  const int n = s.particles.n;
  const int nw = static_cast<int>(walls_host_.size());
  if (s.walls != nw || static_cast<int>(s.wall_active.size()) != nw) {
    std::ostringstream m;
    m << "restore_state: the state has " << s.walls << " walls, this simulation " << nw;
    throw std::invalid_argument(m.str());
  }
  if (s.x_at_build.size() != 3 * static_cast<size_t>(n))
    throw std::invalid_argument("restore_state: the state has no neighbour-list reference positions");
  if (friction_ && s.count.size() != static_cast<size_t>(n))
    throw std::invalid_argument("restore_state: the scene has friction but the state no pair history");
  if (s.capacity < 1) throw std::invalid_argument("restore_state: neighbour capacity must be positive");

  p_ = to_device(s.particles);
  step_ = s.step;
  for (int k = 0; k < nw; ++k) walls_host_[k].active = s.wall_active[k];
  upload_walls();
  if (wall_friction_) {
    wall_history_ = HistoryView("wall_history", n, nw);
    fill_view(wall_history_, s.wall_history, "wall history");
  }
  refresh_max_radius();
  validate_geometry();

  list_ = NeighborList();
  list_.skin = s_.skin;
  list_.capacity = s.capacity;
  if (friction_) {
    list_.count = IntView("neighbor_count", n);
    list_.partner_ids = Int2View("partner_ids", n, s.capacity);
    fill_view(list_.count, s.count, "neighbour counts");
    fill_view(list_.partner_ids, s.partner_ids, "partner ids");
    const size_t cap = static_cast<size_t>(s.capacity);
    if (s.history.size() != static_cast<size_t>(n) * cap * 3) {
      std::ostringstream m;
      m << "restore_state: pair history holds " << s.history.size() << " values, " << n * cap * 3 << " expected";
      throw std::invalid_argument(m.str());
    }
    // Pack the owned slots (partner id above the particle's own) of the saved rows.
    list_.first_owned = IntView("first_owned", n);
    auto first = Kokkos::create_mirror_view(list_.first_owned);
    std::vector<int> owned_first(n);
    int entries = 0;
    for (int i = 0; i < n; ++i) {
      if (s.count[i] < 0 || s.count[i] > s.capacity) {
        std::ostringstream m;
        m << "restore_state: neighbour count " << s.count[i] << " of particle " << i << " is outside [0, "
          << s.capacity << "]";
        throw std::invalid_argument(m.str());
      }
      int k = 0;
      while (k < s.count[i] && s.partner_ids[i * cap + k] < s.particles.id(i)) ++k;
      owned_first[i] = k;
      first(i) = k;
      entries += s.count[i] - k;
    }
    Kokkos::deep_copy(list_.first_owned, first);
    list_.owned_offset = owned_slot_offsets(list_.first_owned, list_.count);
    auto packed = Kokkos::create_mirror_view(Vec3View("shear_history", entries));
    int e = 0;
    for (int i = 0; i < n; ++i)
      for (int k = owned_first[i]; k < s.count[i]; ++k, ++e)
        for (int c = 0; c < 3; ++c) packed(e, c) = s.history[(i * cap + k) * 3 + c];
    list_.history = Vec3View("shear_history", entries);
    Kokkos::deep_copy(list_.history, packed);
  }
  // The list the saved run was using is the one built at x_at_build (rows are sorted by partner id,
  // so the build is deterministic); build it there, carrying the saved history over, then put the
  // particles back where they are now.
  Vec3View now("x_now", n);
  Kokkos::deep_copy(now, p_.x);
  Vec3View at_build("x_at_build", n);
  fill_view(at_build, s.x_at_build, "x_at_build");
  Kokkos::deep_copy(p_.x, at_build);
  build_list();
  Kokkos::deep_copy(p_.x, now);
  // With the saved settings the rebuilt rows are the saved ones; a Simulation with another skin
  // takes the state too (its rows are longer or shorter, the history of every touching pair carried).
  list_.builds = s.builds;
  list_.grow_events = s.grow_events;
  wall_candidates_stale_ = true;
}

}  // namespace kdem

namespace kdem {

namespace {

std::string vec_text(double x, double y, double z) {
  std::ostringstream s;
  s << "(" << x << ", " << y << ", " << z << ")";
  return s.str();
}

}  // namespace

void Simulation::check_health() {
  if (healthy_at_step_ == step_) return;
  if (any_wall_active_) refresh_wall_candidates();
  const HealthScan h = scan_health(p_, s_.box, list_, walls_, static_cast<int>(walls_host_.size()), wall_candidates_);
  const bool overlap = h.pair_overlap > s_.max_overlap || h.wall_overlap > s_.max_overlap;
  if (h.nonfinite < 0 && h.outside < 0 && !overlap) {
    healthy_at_step_ = step_;
    return;
  }

  const HostParticles p = to_host(p_);
  // The stiffness scale for the suggestion: the collision time of the lightest pair.
  double m_min = 0.0;
  for (int i = 0; i < p.n; ++i) m_min = (i == 0 || p.mass(i) < m_min) ? p.mass(i) : m_min;
  const double meff = 0.5 * m_min;
  const double w0sq = s_.contact.kn / meff - 0.25 * s_.contact.gamma_n * s_.contact.gamma_n;
  std::ostringstream advice;
  advice << "; the step is unstable: lower [run].dt (now " << s_.dt << " s";
  if (w0sq > 0.0) {
    const double t_c = M_PI / std::sqrt(w0sq);
    advice << ", " << s_.dt / t_c << " of the lightest pair's collision time " << t_c << " s; 1/50 is safe";
  }
  advice << ") or [contact].kn, or insert the particles without large overlaps";

  std::ostringstream m;
  m << "unstable run at step " << step_ << " (t = " << time() << " s): ";
  if (h.nonfinite >= 0) {
    const int i = h.nonfinite;
    m << "particle id " << p.id(i) << " has a non-finite state: x = " << vec_text(p.x(i, 0), p.x(i, 1), p.x(i, 2))
      << ", v = " << vec_text(p.v(i, 0), p.v(i, 1), p.v(i, 2))
      << ", omega = " << vec_text(p.omega(i, 0), p.omega(i, 1), p.omega(i, 2))
      << ", f = " << vec_text(p.f(i, 0), p.f(i, 1), p.f(i, 2));
  } else if (overlap && h.pair_overlap >= h.wall_overlap) {
    // Find the pair on the host (only on this failure path).
    auto nb = host_copy(list_.neighbors);
    auto cnt = host_copy(list_.count);
    auto img = host_copy(list_.images);
    int bi = 0, bj = 0;
    double worst = -1.0;
    for (int i = 0; i < p.n; ++i)
      for (int k = 0; k < cnt(i); ++k) {
        const int j = nb(i, k);
        const Vec3 d = s_.box.apply_image({p.x(i, 0) - p.x(j, 0), p.x(i, 1) - p.x(j, 1), p.x(i, 2) - p.x(j, 2)}, img(i, k));
        const double ov = (p.radius(i) + p.radius(j) - std::sqrt(dot(d, d))) / std::min(p.radius(i), p.radius(j));
        if (ov > worst) worst = ov, bi = i, bj = j;
      }
    m << "particles id " << p.id(bi) << " and id " << p.id(bj) << " overlap by " << 100.0 * worst
      << " % of the smaller radius (allowed: max_overlap = " << 100.0 * s_.max_overlap << " %) at x = "
      << vec_text(p.x(bi, 0), p.x(bi, 1), p.x(bi, 2));
  } else if (overlap) {
    int bi = 0, bw = 0;
    double worst = -1.0;
    for (int i = 0; i < p.n; ++i)
      for (size_t w = 0; w < walls_host_.size(); ++w) {
        if (!walls_host_[w].active) continue;
        Vec3 del;
        if (!wall_branch(walls_host_[w], {p.x(i, 0), p.x(i, 1), p.x(i, 2)}, del)) continue;
        const double ov = (p.radius(i) - std::sqrt(dot(del, del))) / p.radius(i);
        if (ov > worst) worst = ov, bi = i, bw = static_cast<int>(w);
      }
    m << "particle id " << p.id(bi) << " overlaps wall " << bw << " by " << 100.0 * worst
      << " % of its radius (allowed: max_overlap = " << 100.0 * s_.max_overlap << " %) at x = "
      << vec_text(p.x(bi, 0), p.x(bi, 1), p.x(bi, 2));
  } else {
    const int i = h.outside;
    m << "particle id " << p.id(i) << " left the box at x = " << vec_text(p.x(i, 0), p.x(i, 1), p.x(i, 2))
      << " (box " << vec_text(s_.box.lo[0], s_.box.lo[1], s_.box.lo[2]) << " to "
      << vec_text(s_.box.hi[0], s_.box.hi[1], s_.box.hi[2]) << "; a leak through a wall, or";
    m << " an unstable step)";
  }
  throw InstabilityError(m.str() + advice.str());
}

}  // namespace kdem
