#include "kdem/hopper_protocol.hpp"

#include <Kokkos_Core.hpp>
#include <Kokkos_Timer.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "kdem/hopper_fill.hpp"
#include "kdem/id_order_sum.hpp"
#include "kdem/particle_extent.hpp"
#include "kdem/runner.hpp"
#include "kdem/scene.hpp"
#include "kdem/simulation.hpp"

namespace kdem {

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::fill: return "fill";
    case Phase::settle: return "settle";
    case Phase::shape: return "shape";
    case Phase::static_collect: return "static_collect";
    case Phase::startup: return "startup";
    case Phase::reshape: return "reshape";
    case Phase::flow_collect: return "flow_collect";
    case Phase::close: return "close";
    case Phase::done: return "done";
  }
  return "?";
}

double shaping_radius(const HopperConfig& c, const HopperGeometry& g, double m_s, double tau) {
  const double r_d = c.free_surface_radius;
  return std::sqrt(r_d * r_d + 5.0 * tau * m_s / (g.theta_w * g.thickness * c.density * c.solid_fraction));
}

double surface_drop_mass(const HopperConfig& c, const HopperGeometry& g) {
  const double r_d = c.free_surface_radius, r_e = r_d - c.surface_drop;
  return c.density * c.solid_fraction * g.thickness * g.theta_w * (r_d * r_d - r_e * r_e);
}

uint64_t replica_seed(uint64_t seed, int replica) {
  Rng mix(seed ^ (0xA0761D6478BD642Full * (static_cast<uint64_t>(replica) + 1)));
  return mix.next();
}

Scales dimensionless_scales(const HopperConfig& c) {
  const double d = c.diameter, g = c.gravity, rho = c.density;
  return {d, std::sqrt(d / g), std::sqrt(g * d), rho * g * d, rho * std::sqrt(g) * std::pow(d, 2.5)};
}

double remove_beyond_radius(Simulation& sim, double R, long& removed) {
  const HostParticles h = to_host(sim.particles());
  IntView keep("keep", h.n);
  auto keep_h = Kokkos::create_mirror_view(keep);
  IdOrderSum mass;
  removed = 0;
  for (int i = 0; i < h.n; ++i) {
    keep_h(i) = HopperGeometry::radius(h.x(i, 0), h.x(i, 1)) > R ? 0 : 1;
    if (!keep_h(i)) {
      mass.add(h.id(i), h.mass(i));
      ++removed;
    }
  }
  Kokkos::deep_copy(keep, keep_h);
  sim.remove_particles(keep);
  return mass.total();
}

namespace {

struct Interrupted {};

class ReplicaRunner {
 public:
  ReplicaRunner(const HopperConfig& c, const HopperGeometry& g, const PolarGrid& grid, int replica, double m_s,
                double tau, const ProtocolHooks& hooks)
      : c_(c), g_(g), grid_(grid), hooks_(hooks) {
    r_.replica = replica;
    r_.seed = replica_seed(c.seed, replica);
    r_.m_s_used = m_s;
    r_.tau_used = tau;
    r_.r_d = c.free_surface_radius;
    r_.r_s = shaping_radius(c, g, m_s, tau);
    r_.collection_target_mass = surface_drop_mass(c, g);
  }

  ReplicaResult run(const ReplicaCheckpoint* resume) {
    // Phases before the checkpoint's are done; the checkpoint's own phase continues its loop.
    const Phase from = resume ? resume->phase : Phase::fill;
    if (resume) restore(*resume);
    auto enter = [&](Phase p) { return p >= from; };
    auto resumed = [&](Phase p) { return resume != nullptr && p == from; };
    try {
      if (enter(Phase::fill)) fill();
      if (enter(Phase::settle)) settle(resumed(Phase::settle));
      if (enter(Phase::shape)) shape();
      if (enter(Phase::static_collect)) static_collect(resumed(Phase::static_collect));
      if (enter(Phase::startup)) startup(resumed(Phase::startup));
      if (enter(Phase::reshape)) reshape();
      if (enter(Phase::flow_collect)) flow_collect(resumed(Phase::flow_collect));
      close();
      r_.complete = true;
    } catch (const Interrupted&) {
      finish_phase();
      r_.stopped_in = phase_name(phase_);
      if (r_.t_f.size() > 1) analyse();  // the flow series so far is still worth keeping
    }
    r_.wall_seconds = wall_before_ + wall_.seconds();
    if (sim_) book_mass();
    return std::move(r_);
  }

 private:
  // --- phases ---------------------------------------------------------------------------------
  void fill() {
    begin_phase(Phase::fill);
    const long count = hopper_fill_count(c_, g_, r_.r_s);
    Rng rng(r_.seed);
    double top = 0.0;
    HostParticles h = fill_hopper(c_, g_, count, rng, top);
    const double y_top = std::max(top, g_.y_exit + g_.height) + 2.0 * c_.diameter;
    box_ = g_.box(y_top, 2.0 * c_.diameter, below_removal_margin(y_top));
    make_engine(h);
    sim_->setup();
    r_.mass.n_inserted = h.n;
    IdOrderSum inserted;
    for (int i = 0; i < h.n; ++i) inserted.add(h.id(i), h.mass(i));
    r_.mass.inserted = inserted.total();
    snapshot("filled");
    finish_phase();
  }

  void settle(bool resumed) {
    if (!resumed) begin_phase(Phase::settle);
    const double m_mean = c_.density * M_PI / 6.0 * std::pow(c_.diameter, 3);
    const double threshold = c_.settle_ke * m_mean * c_.gravity * c_.diameter;
    const double t0 = r_.phases.back().t_start;
    for (;;) {
      advance(c_.settle_check_every);
      const double t = sim_->time() - t0;
      const HostParticles h = to_host(sim_->particles());
      const double ke = c_.settle_translational_only ? host_translational_energy(h) : host_kinetic_energy(h);
      const double ke_per_particle = h.n > 0 ? ke / h.n : 0.0;
      last_ke_ratio_ = ke_per_particle / (m_mean * c_.gravity * c_.diameter);
      if (t >= c_.settle_min_time && ke_per_particle < threshold) break;
      if (t > c_.settle_max_time) {
        // Name the particle with the most kinetic energy: one rattler or roller can hold the mean up.
        int hot = 0;
        double hot_ke = -1.0;
        for (int i = 0; i < h.n; ++i) {
          const double ke_i = particle_kinetic_energy(h, i, !c_.settle_translational_only);
          if (ke_i > hot_ke) hot = i, hot_ke = ke_i;
        }
        std::ostringstream m;
        m << "replica " << r_.replica << ": the bed did not settle within protocol.settle_max_time = "
          << c_.settle_max_time << " s (kinetic energy per particle " << last_ke_ratio_
          << " m g d_p, protocol.settle_ke = " << c_.settle_ke << "); raise protocol.settle_max_time or "
          << "protocol.settle_ke";
        if (h.n > 0) {
          const double speed = std::sqrt(h.v(hot, 0) * h.v(hot, 0) + h.v(hot, 1) * h.v(hot, 1) + h.v(hot, 2) * h.v(hot, 2));
          const double spin =
              std::sqrt(h.omega(hot, 0) * h.omega(hot, 0) + h.omega(hot, 1) * h.omega(hot, 1) + h.omega(hot, 2) * h.omega(hot, 2));
          m << ". Most energetic: particle id " << h.id(hot) << " at (" << h.x(hot, 0) << ", " << h.x(hot, 1) << ", "
            << h.x(hot, 2) << ") cm, speed " << speed << " cm/s, spin " << spin << " rad/s, "
            << (h.n * last_ke_ratio_ > 0 ? hot_ke / (h.n * last_ke_ratio_ * m_mean * c_.gravity * c_.diameter) : 0.0)
            << " of the bed's kinetic energy";
          const double translational = particle_kinetic_energy(h, hot, false);
          if (!c_.settle_translational_only && translational < 0.5 * hot_ke)
            m << "; its energy is mostly spin, which nothing damps in a caged particle without contacts, nor about a "
              << "contact normal in this contact law: "
              << "protocol.settle_energy = \"translational\" leaves spin out of the criterion";
        }
        fail(m.str());
      }
      between_intervals();
    }
    r_.settle_time = sim_->time() - t0;
    snapshot("settled");
    finish_phase();
  }

  void shape() {
    begin_phase(Phase::shape);
    // The bed must reach past r_s, or the free surface would not be the arc the protocol assumes.
    const HostParticles h = to_host(sim_->particles());
    double r_max = 0.0;
    for (int i = 0; i < h.n; ++i)
      if (h.x(i, 1) > g_.y_exit) r_max = std::max(r_max, HopperGeometry::radius(h.x(i, 0), h.x(i, 1)));
    if (r_max < r_.r_s + 0.5 * c_.diameter) {
      std::ostringstream m;
      m << "replica " << r_.replica << ": the settled bed reaches r = " << r_max << " cm, below the shaping radius r_s = "
        << r_.r_s << " cm; raise protocol.fill_margin = " << c_.fill_margin << " (or lower protocol.solid_fraction)";
      fail(m.str());
    }
    remove_beyond(r_.r_s);
    snapshot("shaped");
    finish_phase();
  }

  void static_collect(bool resumed) {
    if (!resumed) {
      begin_phase(Phase::static_collect);
      start_fields();
    }
    // In intervals of flow_sample_every steps, so that a checkpoint can fall inside the phase.
    const long end_step = phase_start_step_ + steps_for(c_.static_time);
    while (sim_->step_count() < end_step) {
      advance(std::min(c_.flow_sample_every, end_step - sim_->step_count()));
      if (sim_->step_count() < end_step) between_intervals();
    }
    stop_fields(r_.static_fields);
    snapshot("static_end");
    finish_phase();
  }

  void startup(bool resumed) {
    if (!resumed) {
      begin_phase(Phase::startup);
      sim_->set_wall_active(HopperGeometry::kGate, false);
      open_time_ = sim_->time();
      mass_prev_ = mass_above_exit();
      r_.t_f.push_back(0.0);
      r_.discharged.push_back(0.0);
    }
    const long samples =
        std::max(1L, std::lround(c_.startup_taus * r_.tau_used / (c_.dt * c_.flow_sample_every)));
    for (long k = static_cast<long>(r_.t_f.size()) - 1; k < samples; ++k) {
      advance(c_.flow_sample_every);
      sample_flow();
      if (k + 1 < samples) between_intervals();
    }
    finish_phase();
  }

  void reshape() {
    begin_phase(Phase::reshape);
    // The surface should still be above r_d; if the start-up flow took more than r_s allowed for
    // (m_s or tau underestimated), the bed is lower than configured during collection.
    const double above = mass_above_exit();
    r_.surface_before_reshape = g_.arc_radius_for_area(above / (c_.density * c_.solid_fraction * g_.thickness));
    if (r_.surface_before_reshape < r_.r_d) {
      std::ostringstream m;
      m << "replica " << r_.replica << ": the free surface (" << r_.surface_before_reshape
        << " cm from the mass above the exit) was already below r_d = " << r_.r_d
        << " cm before reshaping: the shaping estimates m_s = " << r_.m_s_used << " g/s, tau = " << r_.tau_used
        << " s are too low (raise protocol.m_s_dimless / tau_dimless, or use shaping_source = \"first_replica\")";
      r_.warnings.push_back(m.str());
      if (hooks_.warning) hooks_.warning(m.str());
    }
    remove_beyond(r_.r_d);
    mass_prev_ = mass_above_exit();  // removal by reshaping is not discharge
    r_.reshape_sample = r_.t_f.size() - 1;
    snapshot("reshaped");
    finish_phase();
  }

  void flow_collect(bool resumed) {
    if (!resumed) {
      begin_phase(Phase::flow_collect);
      r_.n_collect = sim_->particles().n;
      start_fields();
    }
    const double d0 = r_.discharged[r_.reshape_sample], t0 = r_.t_f[r_.reshape_sample];
    for (;;) {
      advance(c_.flow_sample_every);
      sample_flow();
      r_.end_sample = r_.t_f.size() - 1;
      if (r_.discharged.back() - d0 >= r_.collection_target_mass) break;
      if (r_.t_f.back() - t0 > c_.flow_max_time) {
        std::ostringstream m;
        m << "replica " << r_.replica << ": the free surface did not drop by protocol.surface_drop = " << c_.surface_drop
          << " cm within protocol.flow_max_time = " << c_.flow_max_time << " s (discharged "
          << r_.discharged.back() - d0 << " of " << r_.collection_target_mass << " g); is the orifice jammed?";
        fail(m.str());
      }
      between_intervals();
    }
    stop_fields(r_.flowing_fields);
    snapshot("flow_end");
    finish_phase();
  }

  void close() {
    begin_phase(Phase::close);
    sim_->set_wall_active(HopperGeometry::kGate, true);
    finish_phase();
    analyse();
    phase_ = Phase::done;
  }

  // --- measurements ------------------------------------------------------------------------------
  void analyse() {
    const int per_bin = static_cast<int>(std::lround(c_.flow_bin / (c_.dt * c_.flow_sample_every)));
    r_.bins = flow_rate_bins(r_.t_f, r_.discharged, per_bin);
    r_.fit = fit_startup(r_.bins, r_.tau_used);
    r_.steady = steady_rate(r_.t_f, r_.discharged, r_.reshape_sample, r_.end_sample, 5);
  }

  // Checked before anything is recorded, so no state from a blown-up step reaches the output.
  void require_healthy() {
    try {
      sim_->check_health();
    } catch (const InstabilityError& e) {
      unstable(e);
    }
  }
  [[noreturn]] void unstable(const InstabilityError& e) {
    fail("replica " + std::to_string(r_.replica) + " in phase " + phase_name(phase_) + ": " + e.what());
  }

  void sample_flow() {
    require_healthy();
    const double m = mass_above_exit();
    r_.t_f.push_back(sim_->time() - open_time_);
    r_.discharged.push_back(r_.discharged.back() + (mass_prev_ - m));
    mass_prev_ = m;
  }

  // Summed on the host in id order: independent of the thread count and of the particle order
  // (so of rebuild timing). Only positions, masses and ids cross to the host (every
  // flow_sample_every steps).
  double mass_above_exit() const {
    const Particles& p = sim_->particles();
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
    auto mass = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.mass);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.id);
    IdOrderSum m;
    for (int i = 0; i < p.n; ++i)
      if (x(i, 1) > g_.y_exit) m.add(id(i), mass(i));
    return m.total();
  }

  void book_mass() {
    const HostParticles h = to_host(sim_->particles());
    MassBook& b = r_.mass;
    IdOrderSum above, below;
    b.n_above_exit = b.n_below_exit = 0;
    for (int i = 0; i < h.n; ++i) {
      if (h.x(i, 1) > g_.y_exit) {
        above.add(h.id(i), h.mass(i));
        ++b.n_above_exit;
      } else {
        below.add(h.id(i), h.mass(i));
        ++b.n_below_exit;
      }
    }
    b.above_exit = above.total();
    b.below_exit = below.total();
    b.removed_below = removed_below_mass_;
    b.n_removed_below = removed_below_n_;
    b.removed_shaping = removed_shaping_mass_;
    b.n_removed_shaping = removed_shaping_n_;
  }

  // --- fields --------------------------------------------------------------------------------------
  // Sampling every field_sample_every steps of a collection window; other steps pay nothing.
  void start_fields() {
    if (!c_.fields) return;
    fields_ = std::make_unique<FieldAccumulator>(grid_);
    fields_start_step_ = sim_->step_count();
  }
  void stop_fields(FieldSums& out) {
    if (!fields_) return;
    out = fields_->sums();
    out.duration = (sim_->step_count() - fields_start_step_) * c_.dt;
    fields_.reset();
  }

  // How far the box reaches below the removal plane. Particles fall past the plane between two
  // removals (every remove_every steps), and one that left the box first would be taken for an
  // escape. Twice the free-fall speed from the top of the box bounds a falling particle's speed;
  // at least 2 diameters.
  double below_removal_margin(double y_top) const {
    const double interval = c_.remove_every * c_.dt;
    const double speed = 2.0 * std::sqrt(2.0 * c_.gravity * (y_top - g_.removal_y()));
    return std::max(2.0 * c_.diameter, speed * interval + 0.5 * c_.gravity * interval * interval);
  }

  // --- stepping ----------------------------------------------------------------------------------
  long steps_for(double seconds) const { return std::lround(seconds / c_.dt); }

  // Steps in runs up to the next removal, field sample or progress line, so that the engine joins
  // the steps of each run (Simulation::run); the bits are those of stepping one at a time.
  void advance(long steps) {
    while (steps > 0) {
      const long now = sim_->step_count();
      long span = std::min<long>(steps, c_.remove_every - now % c_.remove_every);
      if (fields_)
        span = std::min<long>(span, c_.field_sample_every - (now - fields_start_step_) % c_.field_sample_every);
      if (hooks_.progress) span = std::min<long>(span, kProgressEvery - now % kProgressEvery);
      const int n = sim_->particles().n;  // constant within a span: particles leave only in remove_fallen
      try {
        sim_->run(span);
      } catch (const InstabilityError& e) {
        unstable(e);
      }
      steps -= span;
      r_.steps += span;
      steps_this_run_ += span;
      r_.particle_steps += span * n;
      if (sim_->step_count() % c_.remove_every == 0) remove_fallen();
      if (fields_ && (sim_->step_count() - fields_start_step_) % c_.field_sample_every == 0) fields_->sample(*sim_);
      if (hooks_.progress && sim_->step_count() % kProgressEvery == 0) {
        ProgressInfo info;
        info.replica = r_.replica;
        info.phase = phase_;
        info.sim_time = sim_->time();
        info.steps_per_second = steps_this_run_ / std::max(wall_.seconds(), 1e-9);
        info.particles = sim_->particles().n;
        hooks_.progress(info);
      }
    }
  }
  static constexpr long kProgressEvery = 1000;

  // The end of a sampling interval inside a looping phase: the only place where the state is
  // complete (no half-done interval), so checkpoints are taken, and interrupts honoured, here.
  void between_intervals() {
    const bool stop = hooks_.interrupted && hooks_.interrupted();
    if (hooks_.checkpoint && (stop || (hooks_.checkpoint_due && hooks_.checkpoint_due())))
      hooks_.checkpoint(make_checkpoint());
    if (stop) throw Interrupted{};
  }

  ReplicaCheckpoint make_checkpoint() {
    ReplicaCheckpoint k;
    k.phase = phase_;
    k.partial = r_;
    k.partial.wall_seconds = wall_before_ + wall_.seconds();
    k.engine = sim_->save_state();
    k.box = box_;
    k.phase_start_step = phase_start_step_;
    k.open_time = open_time_;
    k.mass_prev = mass_prev_;
    k.last_ke_ratio = last_ke_ratio_;
    k.removed_below_mass = removed_below_mass_;
    k.removed_shaping_mass = removed_shaping_mass_;
    k.removed_below_n = removed_below_n_;
    k.removed_shaping_n = removed_shaping_n_;
    k.fields_active = fields_ != nullptr;
    if (fields_) {
      k.fields = fields_->sums();
      k.fields_start_step = fields_start_step_;
    }
    k.snapshots = snapshots_;
    return k;
  }

  void restore(const ReplicaCheckpoint& k) {
    if (k.phase != Phase::settle && k.phase != Phase::static_collect && k.phase != Phase::startup &&
        k.phase != Phase::flow_collect)
      throw std::invalid_argument(std::string("a replica checkpoint cannot be taken in phase ") + phase_name(k.phase));
    if (k.partial.replica != r_.replica || k.partial.seed != r_.seed || k.partial.m_s_used != r_.m_s_used ||
        k.partial.tau_used != r_.tau_used)
      throw std::invalid_argument("the replica checkpoint is for another replica, seed or shaping (m_s, tau)");
    r_ = k.partial;
    wall_before_ = k.partial.wall_seconds;
    box_ = k.box;
    make_engine(k.engine.particles);
    sim_->restore_state(k.engine);
    phase_ = k.phase;
    phase_open_ = true;
    phase_start_step_ = k.phase_start_step;
    open_time_ = k.open_time;
    mass_prev_ = k.mass_prev;
    last_ke_ratio_ = k.last_ke_ratio;
    removed_below_mass_ = k.removed_below_mass;
    removed_shaping_mass_ = k.removed_shaping_mass;
    removed_below_n_ = k.removed_below_n;
    removed_shaping_n_ = k.removed_shaping_n;
    if (k.fields_active) {
      fields_ = std::make_unique<FieldAccumulator>(grid_);
      fields_->restore(k.fields);
      fields_start_step_ = k.fields_start_step;
    }
    // The new output has none of this replica's snapshots yet.
    for (const SnapshotRecord& s : k.snapshots) {
      if (hooks_.snapshot) hooks_.snapshot(s.label, s.particles, s.time);
      snapshots_.push_back(s);
    }
  }

  void make_engine(const HostParticles& h) {
    EngineSettings s;
    s.box = box_;
    s.contact = {c_.kn, c_.kt, c_.gamma_n, c_.gamma_t, c_.mu};
    s.gravity = {0.0, -c_.gravity, 0.0};
    s.dt = c_.dt;
    s.skin = c_.skin;
    s.contact_margin = c_.contact_margin;
    s.reorder_every = static_cast<int>(c_.reorder_every);
    s.pair_kernel = pair_kernel_named(c_.pair_kernel);
    s.health_every = static_cast<int>(c_.health_every);
    s.max_overlap = c_.max_overlap;
    sim_ = std::make_unique<Simulation>(s, to_device(h), g_.make_walls({c_.kn, c_.kt, c_.gamma_n, c_.gamma_t, c_.wall_mu}));
  }

  // Particles below the domain leave (discharged); one anywhere else outside the box has escaped
  // the hopper, which is a failure (a leak or an unstable step), never silently dropped.
  void remove_fallen() {
    const Particles& p = sim_->particles();
    const double y_remove = g_.removal_y();
    const int below = count_below(p.x, p.n, 1, y_remove);
    const int escaped = count_outside_except_bottom(p.x, p.n, box_);
    if (escaped > 0) {
      // Name the first of them (lowest id) and where it is, against the box it left.
      const HostParticles h = to_host(sim_->particles());
      int first = -1;
      for (int i = 0; i < h.n; ++i)
        if (outside_except_bottom(h.x(i, 0), h.x(i, 1), box_) && (first < 0 || h.id(i) < h.id(first))) first = i;
      std::ostringstream m;
      m << "replica " << r_.replica << ": " << escaped << " particle(s) left the hopper domain at step "
        << sim_->step_count() << " (t = " << sim_->time() << " s) in phase " << phase_name(phase_);
      if (first >= 0)
        m << "; particle id " << h.id(first) << " at (x, y) = (" << h.x(first, 0) << ", " << h.x(first, 1)
          << ") cm with v = (" << h.v(first, 0) << ", " << h.v(first, 1) << ") cm/s, outside x in [" << box_.lo[0]
          << ", " << box_.hi[0] << "], y <= " << box_.hi[1];
      m << " (a leak through a wall or an unstable time step: try a smaller [run].dt)";
      fail(m.str());
    }
    if (below == 0) return;
    const HostParticles h = to_host(sim_->particles());
    IntView keep("keep", h.n);
    auto keep_h = Kokkos::create_mirror_view(keep);
    IdOrderSum removed;
    for (int i = 0; i < h.n; ++i) {
      keep_h(i) = h.x(i, 1) < y_remove ? 0 : 1;
      if (!keep_h(i)) {
        removed.add(h.id(i), h.mass(i));
        ++removed_below_n_;
      }
    }
    removed_below_mass_ += removed.total();
    Kokkos::deep_copy(keep, keep_h);
    sim_->remove_particles(keep);
  }

  void remove_beyond(double R) {
    long n = 0;
    removed_shaping_mass_ += remove_beyond_radius(*sim_, R, n);
    removed_shaping_n_ += n;
  }

  // --- bookkeeping ---------------------------------------------------------------------------------
  void begin_phase(Phase p) {
    phase_ = p;
    phase_start_step_ = sim_ ? sim_->step_count() : 0;
    PhaseRecord rec;
    rec.name = phase_name(p);
    rec.t_start = sim_ ? sim_->time() : 0.0;
    rec.particles_start = sim_ ? sim_->particles().n : 0;
    r_.phases.push_back(rec);
    phase_open_ = true;
  }

  void finish_phase() {
    if (!phase_open_) return;
    PhaseRecord& rec = r_.phases.back();
    rec.t_end = sim_ ? sim_->time() : 0.0;
    rec.particles_end = sim_ ? sim_->particles().n : 0;
    if (sim_) {
      const HostParticles h = to_host(sim_->particles());
      IdOrderSum mass;
      for (int i = 0; i < h.n; ++i) mass.add(h.id(i), h.mass(i));
      rec.mass_end = mass.total();
    }
    phase_open_ = false;
  }

  void snapshot(const std::string& label) {
    require_healthy();
    SnapshotRecord s{label, sim_->time(), to_host(sim_->particles())};
    if (hooks_.snapshot) hooks_.snapshot(s.label, s.particles, s.time);
    if (hooks_.checkpoint) snapshots_.push_back(std::move(s));  // kept only where a checkpoint may need them
  }

  [[noreturn]] void fail(const std::string& message) {
    finish_phase();
    r_.stopped_in = phase_name(phase_);
    book_mass();
    throw ReplicaFailure(message, std::move(r_));
  }

  const HopperConfig& c_;
  const HopperGeometry& g_;
  const PolarGrid& grid_;
  const ProtocolHooks& hooks_;
  std::unique_ptr<FieldAccumulator> fields_;
  long fields_start_step_ = 0;
  ReplicaResult r_;
  std::unique_ptr<Simulation> sim_;
  Box box_{};
  Phase phase_ = Phase::fill;
  bool phase_open_ = false;
  Kokkos::Timer wall_;
  double wall_before_ = 0.0;  // wall time of the replica before a resume [s]
  long steps_this_run_ = 0;
  long phase_start_step_ = 0;
  std::vector<SnapshotRecord> snapshots_;
  double open_time_ = 0.0, mass_prev_ = 0.0, last_ke_ratio_ = 0.0;
  double removed_below_mass_ = 0.0, removed_shaping_mass_ = 0.0;
  long removed_below_n_ = 0, removed_shaping_n_ = 0;
};

}  // namespace

ReplicaResult run_replica(const HopperConfig& c, const HopperGeometry& g, const PolarGrid& grid, int replica,
                          double m_s, double tau, const ProtocolHooks& hooks, const ReplicaCheckpoint* resume) {
  ReplicaRunner runner(c, g, grid, replica, m_s, tau, hooks);
  return runner.run(resume);
}

}  // namespace kdem
