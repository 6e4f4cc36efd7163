// The simulated system and its time step. The step loop knows neither which scenario nor which contact law it runs.
//
// One step (velocity Verlet, docs/architecture.md):
//   1. half kick   v += F/m dt/2, omega += T/I dt/2        (forces of the previous step)
//   2. drift       x += v dt, orientation rotated by omega dt
//   3. walls       pose at t + dt (prescribed motion; servo offset from its current velocity)
//   4. neighbours  rebuild the candidate lists when two particles together moved more than the skin
//   5. forces      each contact's law in parallel, then a per-particle sum in a fixed order; gravity; damping
//   6. half kick   with the new forces
//   7. servos      new servo velocities from the wall loads
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pavedem/core/binary.hpp"
#include "pavedem/geometry/wall.hpp"
#include "pavedem/neighbor/neighbor.hpp"
#include "pavedem/particles/material.hpp"
#include "pavedem/particles/particles.hpp"
#include "pavedem/world/contacts.hpp"

namespace pavedem {

enum class SpatialOrder { Slabs, Morton };

struct WorldSettings {
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  ///< m/s^2
  double local_damping = 0.0;            ///< PFC/YADE local non-viscous damping coefficient, [0, 1)
  double viscous_damping = 0.0;          ///< global viscous damping rate, 1/s (F -= c m v, T -= c I omega)
  /// Verlet skin, m, held fixed; 0 = automatic: it starts at 0.1 x the mean particle diameter and is adjusted at
  /// every rebuild (World::adapt_skin) between 0.01 and 0.5 mean diameters.
  double skin = 0.0;
  NeighborMethod neighbor = NeighborMethod::Cells;
  /// Renumber particles in space order (`spatial_order`) every this many neighbour-list rebuilds, so that particles
  /// close in space are close in memory; 0 = never. Only for more than `sort_min_particles` particles.
  int sort_every = 20;
  std::size_t sort_min_particles = 2048;
  /// The order of that renumbering (World::spatial_sort). Slabs: slabs one mean diameter thick across the longest
  /// side of the particles' bounding box, one after the other, each along a two-dimensional Morton curve. Morton:
  /// one three-dimensional Morton (Z-order) curve over cells of one mean diameter (the order until 2026-12-21).
  SpatialOrder spatial_order = SpatialOrder::Slabs;
  /// Density scaling (mass scaling) for quasi-static runs, >= 1: every particle's inertia (mass and moments of
  /// inertia) is this many times its material's; its weight is not. Forces are unchanged and accelerations fall by
  /// this factor, so the motion is sqrt(density_scaling) times slower in simulated time and the critical time step
  /// sqrt(density_scaling) times longer: the same number of steps for the same dynamics, but a slowly driven load
  /// (a gyration at a set frequency) takes sqrt(density_scaling) times fewer steps. Faithful only while inertia does
  /// not matter (a small inertial number, GyratoryCompactor::inertial_number). Set before particles are added.
  double density_scaling = 1.0;
  /// Whether particles are added during the run (a particle factory, World::insert_sphere): a checkpoint may then
  /// hold more particles than the scene builds.
  bool growing = false;
  /// Per material: the smallest radius that a factory will add during the run (0 or missing: none), so that the
  /// critical time step covers particles that are not there yet.
  std::vector<double> smallest_radius_to_come;
};

struct Energy {
  double kinetic = 0.0;     ///< J, translational
  double rotational = 0.0;  ///< J
  double potential = 0.0;   ///< J, gravitational, -m g . x
  double elastic = 0.0;     ///< J, stored in contact springs
};

class World {
 public:
  Particles particles;
  std::vector<Material> materials;
  std::vector<Wall> walls;
  InteractionTable interactions;
  WorldSettings settings;

  /// Index of a material by name, or -1.
  int material_index(const std::string& name) const;
  /// The density that gives material `mat`'s particles their inertia: its density x settings.density_scaling.
  double inertial_density(int mat) const {
    return materials[static_cast<std::size_t>(mat)].density * settings.density_scaling;
  }
  /// Adds a solid sphere of material `mat` at its inertial density; returns its index.
  std::size_t add_sphere(const Vec3& pos, double r, int mat, const Vec3& vel = Vec3::Zero(),
                         const Vec3& w = Vec3::Zero()) {
    return particles.add_sphere(pos, r, inertial_density(mat), mat, vel, w);
  }
  /// Adds a sphere between two steps of a run (a particle factory), at rest or moving; returns its index. It carries
  /// its weight from the next step's first half kick on and joins the neighbour lists at the next step, which
  /// rebuilds them. It must not overlap anything (the caller checks). Needs settings.growing.
  std::size_t insert_sphere(const Vec3& pos, double r, int mat, const Vec3& vel = Vec3::Zero(),
                            const Vec3& w = Vec3::Zero());
  /// Particle p's mass as weighed (kg): its inertial mass particles.mass[p] without the density scaling.
  double true_mass(std::size_t p) const { return particles.mass[p] / settings.density_scaling; }
  /// The pairs of materials that can meet (particle-particle and particle-wall) but have no interaction, as text;
  /// empty when every pair is covered.
  std::vector<std::string> missing_interactions() const;
  /// Minimum critical time step over every contact that can occur (s). Needs particles.
  double critical_time_step() const;

  /// Prepares the first step: binder films and laws (prepare_laws()), walls at t = 0, neighbour lists, forces at
  /// t = 0. Call after setting up, with dt.
  void initialize(double dt);
  /// Derives the film thickness of every material with a binder content from its particles, then hands each law its
  /// two materials and the largest particle radius (ContactLaw::prepare). Part of initialize() and restore_state().
  void prepare_laws();
  void step();
  /// For tests: fixes the threads' cumulative shares of the work (nt + 1 values from 0 to 1, for nt threads) instead
  /// of adapting them to timings; an empty vector adapts again. Results must not change (World::balance_threads).
  void pin_thread_shares(std::vector<double> cumulative);

  double time() const { return time_; }
  double dt() const { return dt_; }
  std::uint64_t steps() const { return steps_; }
  std::uint64_t rebuilds() const { return rebuilds_; }
  double skin() const { return skin_; }
  const ContactSet& particle_contacts() const { return pp_; }
  const ContactSet& wall_contacts() const { return pw_; }
  std::size_t active_contacts() const;
  Energy energy() const;
  /// Throws SimulationError naming the first particle with a non-finite state or far outside all walls.
  void check_finite() const;
  /// Signs of an unstable run, as a message naming the particle, its position, the time and the likely cause, or
  /// "" when none: a non-finite state, an overlap above `max_overlap` times the smaller radius (particle or wall), a
  /// particle far outside the region that the walls and the starting particles span.
  std::string stability_problem(double max_overlap) const;
  /// Current index of the particle with output id `id` (particles are renumbered in memory, ids never change).
  std::uint32_t index_of_id(std::int64_t id) const { return index_of_id_[static_cast<std::size_t>(id)]; }
  std::uint64_t sorts() const { return sorts_; }

  /// Writes the complete dynamic state (particles, wall poses and servo states, contact lists with history,
  /// neighbour-list references, counters) so that restore_state() on a world built from the same scene continues
  /// bit for bit as if never stopped.
  void save_state(BinaryWriter& out) const;
  /// Replaces the dynamic state by a saved one; the world must have been built from the same scene (same materials,
  /// laws and walls). Use instead of initialize(). Throws InputError when the image does not fit this world.
  void restore_state(BinaryReader& in);

 private:
  void rebuild_lists();
  /// Contact k's R* and m* (pp_.radius_eff, mass_eff) from its particles, for the kernels; sized by the caller.
  void set_pair_constants(std::size_t k);
  /// Automatic skin: weighs what the candidates out of touch cost per step against what rebuilding costs per step.
  void adapt_skin();
  /// Whether the lists must be rebuilt, given the largest squared particle displacement since the last rebuild (the
  /// second largest is found here when the largest is over half the skin).
  bool needs_rebuild(double d2max) const;
  /// Contact forces and per-particle sums; with `kick` the sums also apply the second half kick of the step.
  void compute_forces(bool kick);
  /// First particle of thread s of nt in the step's parallel loops (s = nt: the particle count): the cached split
  /// of balance_threads() when it was made for nt threads, else an even split by contacts and particles.
  std::size_t thread_split(std::size_t s, std::size_t nt) const;
  /// Before a parallel region (serially): every kBalanceSteps steps, moves each thread's share of the work towards
  /// what it did per second in the force phase since the last time, and recomputes the split after a rebuild.
  /// Results do not depend on the split (every contact and sum does the same arithmetic in the same order), so
  /// timings may steer it: on a VM whose two cores run at different speeds, static halves leave the fast one waiting.
  void balance_threads();
  /// The particle contacts [a, end), each run of one batch family or one law to its kernel; where the family's runs
  /// are short among other laws' contacts, the family kernel takes the whole range at once and the other laws their
  /// runs after it.
  void pair_range(const PairBatch& batch, std::size_t a, std::size_t end) const;
  /// The wall contacts [k0, k1): the whole range to one wall family's kernel when all its laws share that family,
  /// else each run of one law to that law's wall_batch().
  void wall_range(std::size_t k0, std::size_t k1);
  /// Wall contacts [k0, k1) with analytic walls (plane, disc, cylinder): each law's wall loop or family kernel.
  void analytic_wall_range(std::size_t k0, std::size_t k1);
  /// Wall contacts [k0, k1) with mesh walls: each (particle, mesh) pair's contacts, one per convex patch, each in a
  /// slot of the pair's history matched by its normal, summed into the pair's results.
  void mesh_wall_range(std::size_t k0, std::size_t k1);
  /// Doubles of history per wall contact: the laws' largest history, or with a mesh wall kMeshSlots slots of it and
  /// the slot's normal.
  int wall_history_stride() const;
  /// wall_radius_ from the walls (initialize(), restore_state()).
  void set_wall_radii();
  /// For each (particle, mesh) contact of pw_, the triangles within its radius plus `extra` now (the candidates of
  /// its contacts until the next rebuild, as the list itself is): mesh_cand_start_, mesh_cand_.
  void build_mesh_candidates(double extra);
  /// Particle p's force and torque from its contacts, gravity and damping; with `kick` also its second half kick.
  void sum_particle(std::size_t p, bool kick);
  /// sum_particle from adjacency entry s on, with f and t the sums of the entries before it.
  void sum_particle_from(std::size_t p, std::uint32_t s, Vec3 f, Vec3 t, bool kick);
  /// Adds the contacts of adjacency entries [s0, s1) to f and t, in order: the one loop of every particle sum.
  void add_entries(std::uint32_t s0, std::uint32_t s1, Vec3& f, Vec3& t) const;
  /// First half kick and drift of the step; returns the largest squared displacement since the last rebuild.
  double kick_drift();
  void update_servos();
  void build_adjacency();
  void spatial_sort();

  double time_ = 0.0, dt_ = 0.0, skin_ = 0.0;
  Vec3 weight_g_ = Vec3::Zero();  // gravity per unit of inertial mass: settings.gravity / density_scaling
  std::uint64_t steps_ = 0, rebuilds_ = 0, sorts_ = 0;
  std::uint64_t last_rebuild_step_ = 0;  // steps_ at the last rebuild
  double mean_diameter_ = 0.0;           // bounds of the automatic skin
  std::vector<std::uint32_t> index_of_id_;
  std::vector<const PairFamily*> law_family_;  // per law of interactions: its batch family, or null (prepare_laws())
  std::vector<double> family_rows_;            // per law: its kFamilyRow constants for the family kernel
  // The one batch family of the scene's laws when other laws (of no family) are there too, else null (no family,
  // more than one, or every law in it): pair_range() may then pass it a whole mixed range, in which the other laws'
  // rows are zeros (PairFamily).
  const PairFamily* only_family_ = nullptr;
  // The batch family that holds every law of the scene, else null: pair_range() then hands it any range whole, with
  // no scan of the laws along it.
  const PairFamily* every_family_ = nullptr;
  // Per law: its wall family, or null (ContactLaw::wall_family), and its row of constants for the family kernel: a
  // wall range whose laws all share one family goes to that family's kernel whole (wall_range()).
  std::vector<const WallFamily*> law_wall_family_;
  std::vector<double> wall_rows_;
  bool mesh_walls_ = false;   // whether any wall is a mesh (initialize())
  bool lists_stale_ = false;  // particles were inserted since the last rebuild: the next step rebuilds
  std::vector<std::uint32_t> mesh_cand_start_;  // per wall contact k: its mesh triangles mesh_cand_[start[k]..[k+1])
  std::vector<int> mesh_cand_;
  NeighborSearch search_;
  std::vector<PairKey> keys_;
  ContactSet pp_{false}, pw_;  // particle pairs feed no servo: no stiffness or damping kept
  // Per particle, the particle contacts it takes part in: entry 2k (as i) or 2k+1 (as j), in contact order.
  std::vector<std::uint32_t> adj_start_, adj_;
  std::vector<std::uint32_t> adj_count_;   // per thread and particle, while the adjacency is built
  std::vector<std::uint32_t> wall_start_;  // per particle, its range in pw_ (sorted by particle)
  std::vector<std::uint32_t> pp_start_;    // per particle, its contacts as i: a range of pp_ (sorted by (i, j))
  std::vector<std::uint32_t> first_i_;     // per particle, the smallest i of its contacts (i, p), or p itself
  // Thread balance (balance_threads): cumulative work shares (nt + 1, from 0 to 1), the split they give (nt + 1
  // particles, empty when stale), and per thread the seconds and work units (contacts as i plus particles) of its
  // force phase since the last rebalance, one cache line each.
  struct alignas(64) ThreadClock {
    double seconds = 0.0, work = 0.0;
  };
  std::vector<ThreadList<std::uint32_t>> deferred_;  // per thread, its particles summed after the barrier
  // A particle of thread t whose partners i < p before t's range all lie in thread t - 1's range: its sum over those
  // contacts (the leading entries of its adjacency, up to entry s), done by thread t - 1 before the barrier while
  // those contacts are in its cache; thread t goes on from there after the barrier (compute_forces).
  struct alignas(64) LeadingSum {
    std::uint32_t p, s;
    Vec3 f, t;
  };
  std::vector<ThreadList<LeadingSum>> leading_;  // per receiving thread
  // Wall loads: per block of kWallBlock wall contacts (a fixed cut of pw_, whatever the threads) and per wall, the
  // block's sums, added up in block order after the force phase (wall_block_sums).
  struct WallLoad {
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    double stiffness = 0.0, damping = 0.0;
    std::int32_t contacts = 0;
  };
  static constexpr std::size_t kWallBlock = 256;
  std::vector<WallLoad> wall_load_;  // block-major: wall_load_[block * walls.size() + wall]
  void wall_block_sums(std::size_t m);
  std::vector<double> thread_share_;
  std::vector<std::size_t> split_;
  std::vector<ThreadClock> thread_clock_;
  std::uint64_t last_balance_step_ = 0;
  bool shares_pinned_ = false;
  // State at the last rebuild, to decide the next one.
  std::vector<Vec3> x_ref_;
  std::vector<Vec3> box_lo_, box_hi_;  // per thread, at a rebuild (rebuild_lists)
  std::vector<double> box_r_;
  std::vector<Vec3> wall_point_ref_;
  std::vector<Quat> wall_q_ref_;
  double wall_extent_ = 0.0;         // farthest a contact can be from a wall's point, m
  std::vector<double> wall_radius_;  // per wall: a mesh's farthest vertex from its point (a turn moves no point of it
                                     // further than the angle times this), or +inf for the other shapes
  Vec3 domain_lo_ = Vec3::Zero(), domain_hi_ = Vec3::Zero();  // beyond this a particle has left all walls
};

namespace detail {
/// Switches off (false) or back on World::pair_range()'s whole-range passes of the family kernel, for tests that
/// compare them with the run-by-run dispatch (the results are the same bits either way). Not thread-safe: call it
/// between steps.
void set_whole_family_passes(bool on);
}  // namespace detail

}  // namespace pavedem
