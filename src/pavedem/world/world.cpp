#include "pavedem/world/world.hpp"
#include "pavedem/world/integrate.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pavedem/core/simd.hpp"
#include "pavedem/core/thread_slots.hpp"

namespace pavedem {

// Below this many particles a parallel region costs more than it saves.
constexpr std::size_t kParallelMin = 256;
// A (particle, mesh wall) pair keeps up to this many contacts (a sphere in a corner of three faces, and one more);
// a contact found matches a slot whose normal's cosine with its own exceeds kMeshSlotMatch (about 37 deg).
constexpr int kMeshSlots = 4;
constexpr double kMeshSlotMatch = 0.8;

int World::material_index(const std::string& name) const {
  for (std::size_t k = 0; k < materials.size(); ++k)
    if (materials[k].name == name) return static_cast<int>(k);
  return -1;
}

namespace {
/// Smallest radius and mass of the particles of each material (infinite when none).
void smallest_per_material(const Particles& p, int nmat, std::vector<double>& rmin, std::vector<double>& mmin) {
  rmin.assign(nmat, std::numeric_limits<double>::infinity());
  mmin.assign(nmat, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    rmin[p.material[i]] = std::min(rmin[p.material[i]], p.radius[i]);
    mmin[p.material[i]] = std::min(mmin[p.material[i]], p.mass[i]);
  }
}
}  // namespace

std::vector<std::string> World::missing_interactions() const {
  std::vector<std::string> out;
  const int nm = static_cast<int>(materials.size());
  std::vector<double> rmin, mmin;
  smallest_per_material(particles, nm, rmin, mmin);
  for (int a = 0; a < nm; ++a) {
    if (std::isinf(rmin[a])) continue;
    for (int b = a; b < nm; ++b)
      if (!std::isinf(rmin[b]) && !interactions.get(a, b))
        out.push_back(fmt::format("particles \"{}\" - particles \"{}\"", materials[a].name, materials[b].name));
    for (const Wall& w : walls)
      if (!interactions.get(a, w.material))
        out.push_back(fmt::format("particles \"{}\" - wall \"{}\" (material \"{}\")", materials[a].name, w.name,
                                  materials[w.material].name));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double World::critical_time_step() const {
  const int nm = static_cast<int>(materials.size());
  std::vector<double> rmin, mmin;
  smallest_per_material(particles, nm, rmin, mmin);
  for (int a = 0; a < nm && a < static_cast<int>(settings.smallest_radius_to_come.size()); ++a) {
    const double r = settings.smallest_radius_to_come[static_cast<std::size_t>(a)];
    if (r > 0.0 && r < rmin[a]) rmin[a] = r, mmin[a] = inertial_density(a) * 4.0 / 3.0 * kPi * r * r * r;
  }
  double dt = std::numeric_limits<double>::infinity();
  for (int a = 0; a < nm; ++a) {
    if (std::isinf(rmin[a])) continue;
    // Laws that take the time step from the material (Rayleigh time) see its inertial density; mmin is inertial.
    Material inertial = materials[a];
    inertial.density = inertial_density(a);
    for (int b = 0; b < nm; ++b)
      if (!std::isinf(rmin[b]))
        if (const ContactLaw* law = interactions.get(a, b))
          dt = std::min(dt, law->critical_time_step(inertial, rmin[a], mmin[a]));
    for (const Wall& w : walls)
      if (const ContactLaw* law = interactions.get(a, w.material))
        dt = std::min(dt, law->critical_time_step(inertial, rmin[a], mmin[a]));
  }
  return dt;
}

void World::prepare_laws() {
  for (std::size_t m = 0; m < materials.size(); ++m) {
    if (!(materials[m].binder_content > 0.0)) continue;
    std::vector<double> radii, masses;
    for (std::size_t p = 0; p < particles.size(); ++p)
      if (particles.material[p] == static_cast<int>(m))
        radii.push_back(particles.radius[p]), masses.push_back(true_mass(p));
    materials[m].film_thickness =
        derive_binder_film(radii, masses, materials[m].binder_content, materials[m].binder_density);
  }
  double rmax = 0.0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  const auto& laws = interactions.laws();
  for (std::size_t k = 0; k < laws.size(); ++k) {
    const auto [a, b] = interactions.pairs()[k];
    laws[k]->prepare(materials[a], materials[b], rmax);
    laws[k]->set_time_step(dt_);
  }
  // Each law's batch family and row of constants (after prepare(): they may depend on it).
  law_family_.assign(laws.size(), nullptr);
  family_rows_.assign(laws.size() * kFamilyRow, 0.0);
  for (std::size_t k = 0; k < laws.size(); ++k)
    law_family_[k] = laws[k]->pair_family(family_rows_.data() + kFamilyRow * k);
  only_family_ = nullptr;
  for (const PairFamily* f : law_family_) {
    if (!f) continue;
    if (only_family_ && f != only_family_) {  // two families: each one's rows would need the other's zeroed
      only_family_ = nullptr;
      break;
    }
    only_family_ = f;
  }
  // Whole-range passes are for a family among other laws: with every law in it, its runs are the whole range.
  every_family_ = nullptr;
  if (std::find(law_family_.begin(), law_family_.end(), nullptr) == law_family_.end()) {
    every_family_ = only_family_;
    only_family_ = nullptr;
  }
  // The same for wall contacts.
  law_wall_family_.assign(laws.size(), nullptr);
  wall_rows_.assign(laws.size() * kFamilyRow, 0.0);
  for (std::size_t k = 0; k < laws.size(); ++k)
    law_wall_family_[k] = laws[k]->wall_family(wall_rows_.data() + kFamilyRow * k);
}

void World::initialize(double dt) {
  dt_ = dt;
  prepare_laws();
  pp_.stride = interactions.max_history();
  pw_.stride = wall_history_stride();
  mesh_walls_ = std::any_of(walls.begin(), walls.end(), [](const Wall& w) { return w.shape == WallShape::Mesh; });
  set_wall_radii();
  {
    double rs = 0.0;
    for (double r : particles.radius) rs += r;
    mean_diameter_ = particles.size() ? 2.0 * rs / static_cast<double>(particles.size()) : 1e-2;
  }
  skin_ = settings.skin > 0.0 ? settings.skin : 0.1 * mean_diameter_;
  for (Wall& w : walls) w.update_pose(time_);
  // The region a particle may not leave: the starting particles and the walls' points, widened on every side by
  // its own size (and at least 1 m) so that only a run-away particle is caught.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t p = 0; p < particles.size(); ++p) lo = lo.cwiseMin(particles.x[p]), hi = hi.cwiseMax(particles.x[p]);
  for (const Wall& w : walls) {
    lo = lo.cwiseMin(w.point0), hi = hi.cwiseMax(w.point0);
    if (w.shape == WallShape::Cylinder)
      lo = lo.cwiseMin(w.point0 + w.height * w.axis0), hi = hi.cwiseMax(w.point0 + w.height * w.axis0);
    if (w.shape == WallShape::Mesh) lo = lo.cwiseMin(w.mesh->lo), hi = hi.cwiseMax(w.mesh->hi);
  }
  const double span = std::max(1.0, (hi - lo).maxCoeff());
  domain_lo_ = lo - Vec3::Constant(span);
  domain_hi_ = hi + Vec3::Constant(span);
  index_of_id_.assign(particles.size(), 0);
  for (std::size_t p = 0; p < particles.size(); ++p) index_of_id_[particles.id[p]] = static_cast<std::uint32_t>(p);
  rebuild_lists();
  compute_forces(false);
}

namespace {
/// Interleaves the low 22 bits of v with one zero bit between each.
std::uint64_t spread2(std::uint64_t v) {
  v &= 0x3fffff;
  v = (v | v << 16) & 0x0000ffff0000ffffull;
  v = (v | v << 8) & 0x00ff00ff00ff00ffull;
  v = (v | v << 4) & 0x0f0f0f0f0f0f0f0full;
  v = (v | v << 2) & 0x3333333333333333ull;
  v = (v | v << 1) & 0x5555555555555555ull;
  return v;
}

/// Interleaves the low 21 bits of v with two zero bits between each.
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

template <class T>
void permute(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void World::spatial_sort() {
  Particles& P = particles;
  const std::size_t n = P.size();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double rs = 0.0;
  for (std::size_t p = 0; p < n; ++p) lo = lo.cwiseMin(P.x[p]), hi = hi.cwiseMax(P.x[p]), rs += P.radius[p];
  const double h = 2.0 * rs / static_cast<double>(n);  // cells of one mean diameter
  std::vector<std::pair<std::uint64_t, std::uint32_t>> code(n);
  if (settings.spatial_order == SpatialOrder::Slabs) {
    // Slabs of one cell across the longest side a, one after the other; in each, a Morton curve over the other two
    // axes. The threads' ranges (thread_split) are then cut across the longest side, so the particles on a
    // boundary between two threads lie in the few slabs either side of it, together in memory: the cache lines
    // that cross between the two cores each step are few and packed, where along a 3D Morton curve those ~5 % of
    // the bed lay in hundreds of runs spread over both ranges (and the hardware prefetchers of the core that read
    // them pulled in many more). And a particle's partners lie within a slab or two of it in memory, where a 3D
    // Morton curve sends some of them far away at its large jumps: on a bed that leaves the L3 those were misses.
    // Measured in docs/benchmarks.md, "Where the time goes", "Slab order".
    int a = 0;
    (hi - lo).maxCoeff(&a);
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (std::size_t p = 0; p < n; ++p) {
      const Vec3 u = (P.x[p] - lo) / h;
      const std::uint64_t slab = std::min<std::uint64_t>(static_cast<std::uint64_t>(u[a]), 0xfffff);
      const std::uint64_t face = spread2(static_cast<std::uint64_t>(u[b])) | spread2(static_cast<std::uint64_t>(u[c]))
                                                                                 << 1;
      code[p] = {slab << 44 | face, static_cast<std::uint32_t>(p)};
    }
  } else {
    for (std::size_t p = 0; p < n; ++p) {
      const Vec3 u = (P.x[p] - lo) / h;
      code[p] = {spread3(static_cast<std::uint64_t>(u.x())) | spread3(static_cast<std::uint64_t>(u.y())) << 1 |
                     spread3(static_cast<std::uint64_t>(u.z())) << 2,
                 static_cast<std::uint32_t>(p)};
    }
  }
  std::sort(code.begin(), code.end());  // ties broken by the old index: deterministic
  std::vector<std::uint32_t> order(n), new_index(n);
  for (std::size_t k = 0; k < n; ++k)
    order[k] = code[k].second, new_index[code[k].second] = static_cast<std::uint32_t>(k);
  permute(P.x, order);
  permute(P.v, order);
  permute(P.omega, order);
  permute(P.force, order);
  permute(P.torque, order);
  permute(P.q, order);
  permute(P.radius, order);
  permute(P.mass, order);
  permute(P.inertia, order);
  permute(P.material, order);
  permute(P.id, order);
  for (std::size_t p = 0; p < n; ++p) index_of_id_[P.id[p]] = static_cast<std::uint32_t>(p);
  pp_.renumber(new_index, true, interactions);
  pw_.renumber(new_index, false, interactions);
  ++sorts_;
}

void World::adapt_skin() {
  // A candidate pair out of touch costs about one pair evaluation per step (kernel and sums: ~20 ns); a rebuild
  // costs about kRebuildPairs pair evaluations per particle (cell search, carrying history over, adjacency, and
  // now and then the spatial sort: ~500 ns per particle), spread over the steps the list lasted. The skin is
  // nudged until the two are within a factor 2 of each other, which is near the optimum of their sum (the shell
  // grows about linearly with the skin, the list's life likewise). Only counts enter, never timings, so a run is
  // the same on any machine and thread count.
  constexpr double kRebuildPairs = 30.0;
  const std::uint64_t life = std::max<std::uint64_t>(1, steps_ - last_rebuild_step_);
  std::size_t touching = 0;
  for (std::uint8_t a : pp_.active) touching += a == 1;
  const double shell = static_cast<double>(pp_.size() - touching);
  const double rebuild = kRebuildPairs * static_cast<double>(particles.size()) / static_cast<double>(life);
  if (shell > 2.0 * rebuild)
    skin_ *= 0.8;
  else if (shell < 0.5 * rebuild)
    skin_ *= 1.25;
  skin_ = std::clamp(skin_, 0.01 * mean_diameter_, 0.5 * mean_diameter_);
}

std::size_t World::insert_sphere(const Vec3& pos, double r, int mat, const Vec3& vel, const Vec3& w) {
  if (!settings.growing) throw std::logic_error("World::insert_sphere needs settings.growing");
  const std::size_t p = add_sphere(pos, r, mat, vel, w);
  particles.force[p] = true_mass(p) * settings.gravity;  // its first half kick: the weight alone
  index_of_id_.push_back(static_cast<std::uint32_t>(p));
  x_ref_.push_back(pos);
  // The running mean diameter bounds the automatic skin; a world that began empty has it from its particles now.
  const double n = static_cast<double>(particles.size());
  mean_diameter_ = n > 1.0 ? mean_diameter_ + (2.0 * r - mean_diameter_) / n : 2.0 * r;
  split_.clear();
  lists_stale_ = true;
  return p;
}

void World::rebuild_lists() {
  lists_stale_ = false;
  if (settings.skin <= 0.0 && rebuilds_ > 0) adapt_skin();
  last_rebuild_step_ = steps_;
  if (settings.sort_every > 0 && particles.size() >= settings.sort_min_particles &&
      rebuilds_ % static_cast<std::uint64_t>(settings.sort_every) == 0)
    spatial_sort();
  const double reach = interactions.max_reach();
  const double extra = reach + skin_;
  search_.particle_pairs(settings.neighbor, particles.x, particles.radius, extra, keys_);
  pp_.adopt(keys_);
  search_.wall_pairs(particles.x, particles.radius, walls, extra, keys_);
  pw_.adopt(keys_);
  if (mesh_walls_) build_mesh_candidates(extra);
  // The laws of the new pairs, the displacement reference and the bounding box: per particle or per contact, in
  // parallel (minima and maxima do not depend on the order they are taken in).
  const std::size_t n = particles.size(), npp = pp_.size(), npw = pw_.size();
  pp_.radius_eff.resize(npp);
  pp_.mass_eff.resize(npp);
  x_ref_.resize(n);
  const std::size_t nt = static_cast<std::size_t>(omp_get_max_threads());
  box_lo_.assign(nt, Vec3::Constant(std::numeric_limits<double>::infinity()));
  box_hi_.assign(nt, Vec3::Constant(-std::numeric_limits<double>::infinity()));
  box_r_.assign(nt, 0.0);
#pragma omp parallel if (n > kParallelMin)
  {
    const std::size_t tn = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const Particles& P = particles;
    for (std::size_t k = npp * t / tn; k < npp * (t + 1) / tn; ++k) {
      pp_.law[k] = static_cast<std::int16_t>(interactions.index(P.material[pp_.i[k]], P.material[pp_.j[k]]));
      set_pair_constants(k);
    }
    for (std::size_t k = npw * t / tn; k < npw * (t + 1) / tn; ++k)
      pw_.law[k] = static_cast<std::int16_t>(interactions.index(P.material[pw_.i[k]], walls[pw_.j[k]].material));
    Vec3 lo = box_lo_[t], hi = box_hi_[t];
    double rmax = 0.0;
    for (std::size_t p = n * t / tn; p < n * (t + 1) / tn; ++p) {
      x_ref_[p] = P.x[p];
      lo = lo.cwiseMin(P.x[p]);
      hi = hi.cwiseMax(P.x[p]);
      rmax = std::max(rmax, P.radius[p]);
    }
    box_lo_[t] = lo;
    box_hi_[t] = hi;
    box_r_[t] = rmax;
  }
  build_adjacency();
  wall_point_ref_.resize(walls.size());
  wall_q_ref_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    wall_point_ref_[w] = walls[w].point;
    wall_q_ref_[w] = walls[w].orientation;
  }
  // How far from a wall's point a contact can lie: the particles' bounding box, seen from the wall.
  Vec3 bmin = Vec3::Constant(std::numeric_limits<double>::infinity()), bmax = -bmin;
  double rmax = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    bmin = bmin.cwiseMin(box_lo_[t]);
    bmax = bmax.cwiseMax(box_hi_[t]);
    rmax = std::max(rmax, box_r_[t]);
  }
  wall_extent_ = 0.0;
  if (!particles.x.empty())
    for (const Wall& w : walls)
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner((c & 1) ? bmax.x() : bmin.x(), (c & 2) ? bmax.y() : bmin.y(), (c & 4) ? bmax.z() : bmin.z());
        wall_extent_ = std::max(wall_extent_, (corner - w.point).norm() + rmax + 4.0 * skin_);
      }
  ++rebuilds_;
}

namespace {
/// For a contact list sorted by its first particle `i`: start[p] is the first contact of particle p (n + 1 entries).
void starts_by_particle(const std::vector<std::uint32_t>& i, std::size_t n, std::vector<std::uint32_t>& start) {
  start.assign(n + 1, 0);
  for (std::uint32_t p : i) ++start[p + 1];
  for (std::size_t p = 0; p < n; ++p) start[p + 1] += start[p];
}
}  // namespace

void World::build_adjacency() {
  // Particle p's adjacency lists its contacts in contact order, 2k + 1 where p is the contact's j, 2k where it is its
  // i. Built on every thread in that order: each thread counts the entries of one block of contacts per particle,
  // a prefix over (particle, thread) gives each thread its first slot per particle, and each thread fills its own.
  const std::size_t n = particles.size(), nc = pp_.size();
  const int nthreads = n > kParallelMin ? omp_get_max_threads() : 1;
  adj_start_.resize(n + 1);
  adj_count_.resize(static_cast<std::size_t>(nthreads) * n);
  pp_start_.resize(n + 1);
  first_i_.resize(n);
#pragma omp parallel num_threads(nthreads) if (nthreads > 1)
  {
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t kb = nc * t / nt, ke = nc * (t + 1) / nt;
    std::uint32_t* count = adj_count_.data() + t * n;
    std::fill_n(count, n, 0u);
    for (std::size_t k = kb; k < ke; ++k) {
      ++count[pp_.i[k]];
      ++count[pp_.j[k]];
    }
#pragma omp barrier
#pragma omp single
    adj_.resize(thread_slots(adj_count_.data(), nt, n, adj_start_.data()));  // implied barrier
    for (std::size_t k = kb; k < ke; ++k) {
      adj_[count[pp_.i[k]]++] = static_cast<std::uint32_t>(2 * k);
      adj_[count[pp_.j[k]]++] = static_cast<std::uint32_t>(2 * k + 1);
    }
#pragma omp barrier
    // pp_ is sorted by (i, j): particle p's contacts as i are [pp_start_[p], pp_start_[p + 1]), found by a binary
    // search per particle. Its entries as j come first in its adjacency, sorted by i: the first one names the
    // smallest i it waits for (compute_forces).
    const std::size_t pb = n * t / nt, pe = n * (t + 1) / nt;
    for (std::size_t p = pb; p < pe; ++p) {
      pp_start_[p] = static_cast<std::uint32_t>(
          std::lower_bound(pp_.i.begin(), pp_.i.end(), static_cast<std::uint32_t>(p)) - pp_.i.begin());
      const bool as_j = adj_start_[p] < adj_start_[p + 1] && (adj_[adj_start_[p]] & 1u);
      first_i_[p] = as_j ? pp_.i[adj_[adj_start_[p]] >> 1] : static_cast<std::uint32_t>(p);
    }
  }
  pp_start_[n] = static_cast<std::uint32_t>(nc);
  starts_by_particle(pw_.i, n, wall_start_);  // pw_ is sorted by particle too
  split_.clear();                             // the thread split follows the new lists (balance_threads)
}

bool World::needs_rebuild(double d2max) const {
  const double dp = std::sqrt(d2max);
  // A pair outside the lists was at least the skin apart (beyond its reach) at the last rebuild: it can touch only
  // once the two have moved the skin between them, which the two largest displacements bound. So one fast particle
  // (a mastic ball rattling in a void) may go up to the skin less the second largest before the lists are rebuilt,
  // not half the skin.
  if (2.0 * dp > skin_) {
    const std::size_t n = particles.size();
    double first = 0.0, second = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
      const double d2 = (particles.x[p] - x_ref_[p]).squaredNorm();
      if (d2 > second) {
        second = std::min(d2, first);
        first = std::max(d2, first);
      }
    }
    if (std::sqrt(first) + std::sqrt(second) > skin_) return true;
  }
  double dw = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const double angle = walls[w].orientation.angularDistance(wall_q_ref_[w]);
    // A plane carried along itself (a gyratory plate following the mould) comes no nearer to any particle.
    const Vec3 moved = walls[w].point - wall_point_ref_[w];
    const double shift = walls[w].shape == WallShape::Plane ? std::abs(moved.dot(walls[w].axis)) : moved.norm();
    dw = std::max(dw, shift + angle * std::min(wall_extent_, wall_radius_[w]));
  }
  return dp + dw > skin_;
}

namespace {
bool g_whole_family_passes = true;
}

void detail::set_whole_family_passes(bool on) { g_whole_family_passes = on; }

void World::pair_range(const PairBatch& batch, std::size_t a, std::size_t end) const {
  // Each run of contacts whose laws share a batch family goes to that family's kernel with the laws' rows of
  // constants (a mixture's laws alternate along the list), each run of one law outside any family to that law's
  // batch kernel (one virtual call per run).
  const auto& laws = interactions.laws();
  const std::int16_t* law = pp_.law.data();
  if (every_family_ && g_whole_family_passes) {
    // Every law in one family (a mixture of stones and mastic with Hertz-Mindlin laws): the range is one run, and
    // scanning it for where its laws change cost more than the kernel's reading each contact's row (its branch on
    // the law mispredicts where two laws alternate). With one law, the kernel reads that law's row only.
    if (end > a) {
      if (laws.size() == 1)
        every_family_->kernel(batch, a, end, nullptr, family_rows_.data(), 1);
      else
        every_family_->kernel(batch, a, end, law, family_rows_.data(), static_cast<int>(laws.size()));
    }
    return;
  }
  if (only_family_ && g_whole_family_passes && end > a) {
    // Where a family's contacts alternate with other laws' (stones with Hertz-Mindlin among mastic with Burger's
    // law), its runs are a few contacts long and its vector kernel runs mostly on its scalar tails. Then the
    // family kernel takes the whole range, leaving the other laws' contacts (rows of zeros) as they are, and each
    // of those laws its runs after it: every contact gets the same arithmetic as run by run, so the same bits.
    std::size_t members = 0, runs = 0;
    for (std::size_t k = a; k < end; ++k) {
      const bool in = law_family_[law[k]] == only_family_;
      members += in;
      runs += in && (k == a || law_family_[law[k - 1]] != only_family_);
    }
    const std::size_t n = end - a;
    // Worth it when the members' runs are short (under 16 contacts on average) and the members at least a quarter
    // of the range (the kernel's lanes spent on the others' contacts are wasted).
    if (members < n && 4 * members >= n && members < 16 * runs) {
      only_family_->kernel(batch, a, end, law, family_rows_.data(), static_cast<int>(laws.size()));
      for (std::size_t k = a; k < end;) {
        std::size_t e = k + 1;
        if (law_family_[law[k]] != only_family_) {
          while (e < end && law[e] == law[k]) ++e;
          laws[law[k]]->pair_batch(batch, k, e);
        }
        k = e;
      }
      return;
    }
  }
  while (a < end) {
    std::size_t e = a + 1;
    if (const PairFamily* f = law_family_[law[a]]) {
      // The run of the family, and whether it holds more than one law (else the kernel reads one row).
      const std::int16_t l0 = law[a];
      bool mixed = false;
      for (; e < end; ++e) {
        const std::int16_t l = law[e];
        if (l == l0) continue;
        if (law_family_[l] != f) break;
        mixed = true;
      }
      if (mixed)
        f->kernel(batch, a, e, law, family_rows_.data(), static_cast<int>(laws.size()));
      else
        f->kernel(batch, a, e, nullptr, family_rows_.data() + kFamilyRow * l0, 1);
    } else {
      while (e < end && law[e] == law[a]) ++e;
      laws[law[a]]->pair_batch(batch, a, e);
    }
    a = e;
  }
}

void World::set_wall_radii() {
  wall_radius_.assign(walls.size(), std::numeric_limits<double>::infinity());
  for (std::size_t w = 0; w < walls.size(); ++w)
    if (walls[w].shape == WallShape::Mesh) {
      double r = 0.0;
      for (const Vec3& v : walls[w].mesh->mesh.vertices) r = std::max(r, (v - walls[w].point0).norm());
      wall_radius_[w] = r;
    }
}

void World::build_mesh_candidates(double extra) {
  const std::size_t npw = pw_.size();
  mesh_cand_start_.assign(npw + 1, 0);
  mesh_cand_.clear();
  std::vector<int> scratch;
  for (std::size_t k = 0; k < npw; ++k) {
    const Wall& w = walls[pw_.j[k]];
    if (w.shape == WallShape::Mesh) {
      const std::uint32_t i = pw_.i[k];
      w.mesh_candidates(particles.x[i], particles.radius[i], extra, mesh_cand_, scratch);
    }
    mesh_cand_start_[k + 1] = static_cast<std::uint32_t>(mesh_cand_.size());
  }
}

int World::wall_history_stride() const {
  const bool mesh = std::any_of(walls.begin(), walls.end(), [](const Wall& w) { return w.shape == WallShape::Mesh; });
  const int h = interactions.max_history();
  return mesh ? kMeshSlots * (h + 3) : h;
}

void World::wall_range(std::size_t k0, std::size_t k1) {
  if (!mesh_walls_) {
    analytic_wall_range(k0, k1);
    return;
  }
  for (std::size_t k = k0; k < k1;) {
    const bool mesh = walls[pw_.j[k]].shape == WallShape::Mesh;
    std::size_t e = k + 1;
    while (e < k1 && (walls[pw_.j[e]].shape == WallShape::Mesh) == mesh) ++e;
    if (mesh)
      mesh_wall_range(k, e);
    else
      analytic_wall_range(k, e);
    k = e;
  }
}

void World::mesh_wall_range(std::size_t k0, std::size_t k1) {
  // The candidates: the triangles within reach plus the skin at the last rebuild (build_mesh_candidates). A slot:
  // the contact's normal at its last evaluation (zero: free) and the law's history. A contact found this
  // step takes the slot whose normal is nearest its own (cosine above kMeshSlotMatch), best pairs first, so that
  // tangential history follows a contact across triangles, edges and vertices; the others take free slots, and
  // slots that found no contact are cleared.
  thread_local std::vector<MeshContact> found;
  thread_local std::vector<int> scratch;
  const Particles& P = particles;
  const auto& laws = interactions.laws();
  const int h = interactions.max_history(), slot = h + 3;
  for (std::size_t k = k0; k < k1; ++k) {
    const std::uint32_t i = pw_.i[k];
    const Wall& w = walls[pw_.j[k]];
    const ContactLaw& law = *laws[pw_.law[k]];
    double* hist = pw_.history.data() + k * static_cast<std::size_t>(pw_.stride);
    found.clear();
    scratch.assign(mesh_cand_.begin() + mesh_cand_start_[k], mesh_cand_.begin() + mesh_cand_start_[k + 1]);
    w.mesh_contacts_among(P.x[i], P.radius[i], law.reach(), scratch, found);
    if (found.size() > static_cast<std::size_t>(kMeshSlots)) {  // the deepest ones
      std::partial_sort(found.begin(), found.begin() + kMeshSlots, found.end(),
                        [](const MeshContact& a, const MeshContact& b) { return a.overlap > b.overlap; });
      found.resize(kMeshSlots);
    }
    const int nc = static_cast<int>(found.size());
    int slot_of[kMeshSlots], contact_of[kMeshSlots];
    std::fill_n(slot_of, kMeshSlots, -1);
    std::fill_n(contact_of, kMeshSlots, -1);
    for (;;) {  // greedy: the best-aligned (contact, slot) pair first
      double best = kMeshSlotMatch;
      int bc = -1, bs = -1;
      for (int c = 0; c < nc; ++c)
        if (slot_of[c] < 0)
          for (int s = 0; s < kMeshSlots; ++s) {
            const double* ns = hist + s * slot;
            if (contact_of[s] >= 0 || (ns[0] == 0.0 && ns[1] == 0.0 && ns[2] == 0.0)) continue;
            const double d = found[c].normal.dot(Vec3(ns[0], ns[1], ns[2]));
            if (d > best) best = d, bc = c, bs = s;
          }
      if (bc < 0) break;
      slot_of[bc] = bs;
      contact_of[bs] = bc;
    }
    for (int s = 0; s < kMeshSlots; ++s) {  // a slot in use has a normal; a free one is all zeros already
      double* ns = hist + s * slot;
      if (contact_of[s] < 0 && (ns[0] != 0.0 || ns[1] != 0.0 || ns[2] != 0.0)) std::fill_n(ns, slot, 0.0);
    }
    for (int c = 0; c < nc; ++c)
      if (slot_of[c] < 0)
        for (int s = 0; s < kMeshSlots; ++s)
          if (contact_of[s] < 0) {
            slot_of[c] = s;
            contact_of[s] = c;
            break;
          }
    Vec3 force = Vec3::Zero(), ti = Vec3::Zero(), tj = Vec3::Zero();
    double fn = 0.0, stiffness = 0.0, damping = 0.0, energy = 0.0;
    bool active = false;
    const double ri = P.radius[i];
    for (int c = 0; c < nc; ++c) {
      const MeshContact& mc = found[c];
      double* sh = hist + slot_of[c] * slot;
      sh[0] = mc.normal.x(), sh[1] = mc.normal.y(), sh[2] = mc.normal.z();
      ContactKinematics kin;
      kin.overlap = mc.overlap;
      kin.normal = mc.normal;
      const double li = ri - 0.5 * kin.overlap;
      const Vec3 cp = P.x[i] + li * kin.normal;
      kin.rel_velocity = P.v[i] + P.omega[i].cross(li * kin.normal) - w.velocity_at(cp);
      kin.rel_omega = P.omega[i] - w.omega;
      kin.radius_eff = ri;
      kin.mass_eff = P.mass[i];
      kin.dt = dt_;
      ContactResult res;
      law.compute(kin, sh + 3, res);
      if (!res.active) continue;
      active = true;
      force += res.force;
      ti += li * kin.normal.cross(res.force) + res.torque;
      tj += (cp - w.point).cross(-res.force) - res.torque;
      fn += res.normal_force;
      stiffness += res.stiffness;
      damping += res.damping;
      energy += res.energy;
    }
    pw_.force[k] = force;
    pw_.torque_i[k] = ti;
    pw_.torque_j[k] = tj;
    pw_.normal_force[k] = fn;
    pw_.stiffness[k] = stiffness;
    pw_.damping[k] = damping;
    pw_.energy[k] = energy;
    pw_.active[k] = active ? 1 : nc > 0 ? 2 : 0;
  }
}

void World::analytic_wall_range(std::size_t k0, std::size_t k1) {
  // Each run of contacts with one law goes through that law's wall loop (its force inlined, contact/wall_kernel.hpp).
  const Particles& P = particles;
  const auto& laws = interactions.laws();
  const WallBatch b{P.x.data(),
                    P.v.data(),
                    P.omega.data(),
                    P.radius.data(),
                    P.mass.data(),
                    pw_.i.data(),
                    pw_.j.data(),
                    walls.data(),
                    pw_.history.data(),
                    pw_.stride,
                    pw_.force.data(),
                    pw_.torque_i.data(),
                    pw_.torque_j.data(),
                    pw_.normal_force.data(),
                    pw_.stiffness.data(),
                    pw_.damping.data(),
                    pw_.energy.data(),
                    pw_.active.data(),
                    dt_};
  // Stones and mastic against the same steel: their laws alternate along the list, a contact or two each. When all
  // share one wall family (tested without a branch per contact), the range goes to that family's kernel, which
  // takes each contact's constants from its own law's row, so its blocks are full.
  const WallFamily* family = k1 > k0 ? law_wall_family_[pw_.law[k0]] : nullptr;
  bool one_family = family != nullptr;
  for (std::size_t k = k0; k < k1; ++k) one_family &= law_wall_family_[pw_.law[k]] == family;
  if (one_family) {
    family->kernel(b, k0, k1, pw_.law.data(), wall_rows_.data(), static_cast<int>(laws.size()));
    return;
  }
  for (std::size_t k = k0; k < k1;) {
    const std::int16_t l = pw_.law[k];
    std::size_t e = k + 1;
    while (e < k1 && pw_.law[e] == l) ++e;
    laws[l]->wall_batch(b, k, e);
    k = e;
  }
}

void World::set_pair_constants(std::size_t k) {
  const std::uint32_t i = pp_.i[k], j = pp_.j[k];
  pp_.radius_eff[k] = reduced(particles.radius[i], particles.radius[j]);
  pp_.mass_eff[k] = reduced(particles.mass[i], particles.mass[j]);
}

[[gnu::always_inline]] inline void World::sum_particle(std::size_t p, bool kick) {
  sum_particle_from(p, adj_start_[p], particles.mass[p] * weight_g_, Vec3::Zero(), kick);
}

[[gnu::always_inline]] inline void World::add_entries(std::uint32_t s0, std::uint32_t s1, Vec3& f, Vec3& t) const {
  // Per-particle sums in a fixed order (contact order), so the result is the same for any thread count. A contact
  // that carries no load has zero force and torque (PairBatch), so every contact is added without a test: a branch
  // on the state would be mispredicted often.
  const Vec3* __restrict FP = pp_.force.data();
  const Vec3* __restrict TI = pp_.torque_i.data();
  const Vec3* __restrict TJ = pp_.torque_j.data();
  const std::uint32_t* __restrict ADJ = adj_.data();
  for (std::uint32_t s = s0; s < s1; ++s) {
    // Without branches (i or j is a coin toss for the predictor): the sign and the torque array are selected.
    // f + (-1 F) is exactly f - F.
    const std::uint32_t e = ADJ[s];
    const std::size_t k = e >> 1;
    const double sign = 1.0 - 2.0 * static_cast<double>(e & 1u);
    const Vec3* tq = (e & 1u) ? TJ : TI;
    f += sign * FP[k];
    t += tq[k];
  }
}

[[gnu::always_inline]] inline void World::sum_particle_from(std::size_t p, std::uint32_t s0, Vec3 f, Vec3 t,
                                                            bool kick) {
  // f starts as the weight: inertial mass / density_scaling x g.
  Particles& P = particles;
  add_entries(s0, adj_start_[p + 1], f, t);
  for (std::uint32_t k = wall_start_[p]; k < wall_start_[p + 1]; ++k) {
    if (pw_.active[k] != 1) continue;
    f += pw_.force[k];
    t += pw_.torque_i[k];
  }
  const double alpha = settings.local_damping, visc = settings.viscous_damping;
  if (visc > 0.0) {
    f -= visc * P.mass[p] * P.v[p];
    t -= visc * P.inertia[p].cwiseProduct(P.omega[p]);
  }
  if (alpha > 0.0) {
    // Local non-viscous damping: each component reduced by alpha |F| against the direction of motion. The sign of
    // the motion as a number (1, -1, or 0 at rest, which leaves the component as it is: x - 0 is x), not as a
    // branch: the signs change from particle to particle, and the branches mispredicted (a tenth of the main job's
    // time).
    for (int c = 0; c < 3; ++c) {
      const double sv = static_cast<double>((P.v[p][c] > 0.0) - (P.v[p][c] < 0.0));
      const double sw = static_cast<double>((P.omega[p][c] > 0.0) - (P.omega[p][c] < 0.0));
      f[c] -= alpha * std::abs(f[c]) * sv;
      t[c] -= alpha * std::abs(t[c]) * sw;
    }
  }
  P.force[p] = f;
  P.torque[p] = t;
  if (kick) {
    // The second half kick of the step, fused with the sums to save a pass over the particles.
    const double h = 0.5 * dt_;
    P.v[p] += (h / P.mass[p]) * f;
    // Spheres: isotropic inertia, so d(omega)/dt = T / I in the world frame. Clumps will integrate the Euler
    // equations in the body frame here (their inertia is not isotropic).
    P.omega[p] += (h / P.inertia[p].x()) * t;
  }
}

namespace {
/// The first particle where the running count of contacts as i (pp_start) plus particles reaches `target`: one
/// particle weighs about as much as one contact.
std::size_t work_point(const std::vector<std::uint32_t>& pp_start, std::size_t n, std::size_t target) {
  std::size_t lo = 0, hi = n;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (pp_start[mid] + mid < target)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}
constexpr std::uint64_t kBalanceSteps = 64;
}  // namespace

std::size_t World::thread_split(std::size_t s, std::size_t nt) const {
  const std::size_t n = particles.size();
  if (s == 0) return 0;
  if (s >= nt) return n;
  if (split_.size() == nt + 1) return split_[s];
  if (pp_start_.size() != n + 1) return n * s / nt;  // no lists for these particles yet
  return work_point(pp_start_, n, (pp_.size() + n) * s / nt);
}

void World::pin_thread_shares(std::vector<double> cumulative) {
  shares_pinned_ = !cumulative.empty();
  thread_share_ = std::move(cumulative);
  thread_clock_.assign(thread_share_.empty() ? 0 : thread_share_.size() - 1, ThreadClock{});
  split_.clear();
}

void World::balance_threads() {
  const std::size_t n = particles.size();
  const std::size_t nt = static_cast<std::size_t>(omp_get_max_threads());
  if (n <= kParallelMin || nt < 2 || pp_start_.size() != n + 1) {
    split_.clear();
    return;
  }
  if (thread_share_.size() != nt + 1) {  // new thread count (or a pin for another one): even shares, fresh clocks
    shares_pinned_ = false;
    thread_share_.resize(nt + 1);
    for (std::size_t t = 0; t <= nt; ++t) thread_share_[t] = static_cast<double>(t) / static_cast<double>(nt);
    thread_clock_.assign(nt, ThreadClock{});
    split_.clear();
    last_balance_step_ = steps_;
  }
  if (!shares_pinned_ && steps_ >= last_balance_step_ + kBalanceSteps) {
    // Each thread's speed in work units per second; its new share is halfway between the old one and the share that
    // would have let all threads finish together, and never below a fifth of an even share.
    // No allocation: the new shares are computed twice, once for their sum and once to be stored.
    bool timed = true;
    double total = 0.0;
    for (const ThreadClock& c : thread_clock_) {
      timed = timed && c.seconds > 0.0 && c.work > 0.0;
      if (timed) total += c.work / c.seconds;
    }
    if (timed) {
      const auto share = [&](std::size_t t, double old) {
        const ThreadClock& c = thread_clock_[t];
        return std::max(0.2 / static_cast<double>(nt), 0.5 * old + 0.5 * c.work / c.seconds / total);
      };
      double sum = 0.0;
      for (std::size_t t = 0; t < nt; ++t) sum += share(t, thread_share_[t + 1] - thread_share_[t]);
      double old_lo = 0.0;  // the old thread_share_[t], overwritten in the previous pass of the loop
      for (std::size_t t = 0; t < nt; ++t) {
        const double old_hi = thread_share_[t + 1];
        thread_share_[t + 1] = thread_share_[t] + share(t, old_hi - old_lo) / sum;
        old_lo = old_hi;
      }
      thread_share_[nt] = 1.0;
      split_.clear();
    }
    thread_clock_.assign(nt, ThreadClock{});
    last_balance_step_ = steps_;
  }
  if (split_.size() != nt + 1) {
    split_.resize(nt + 1);
    const double all = static_cast<double>(pp_.size() + n);
    split_[0] = 0;
    for (std::size_t t = 1; t < nt; ++t)
      split_[t] = std::max(split_[t - 1], work_point(pp_start_, n, static_cast<std::size_t>(all * thread_share_[t])));
    split_[nt] = n;
  }
}

void World::compute_forces(bool kick) {
  Particles& P = particles;
  const std::size_t n = P.size();
  weight_g_ = settings.gravity / settings.density_scaling;  // exactly settings.gravity without scaling
  const PairBatch batch{P.x.data(),
                        P.v.data(),
                        P.omega.data(),
                        P.radius.data(),
                        P.mass.data(),
                        pp_.i.data(),
                        pp_.j.data(),
                        pp_.history.data(),
                        pp_.stride,
                        pp_.force.data(),
                        pp_.torque_i.data(),
                        pp_.torque_j.data(),
                        pp_.normal_force.data(),
                        pp_.loads ? pp_.stiffness.data() : nullptr,
                        pp_.loads ? pp_.damping.data() : nullptr,
                        pp_.energy.data(),
                        pp_.active.data(),
                        dt_,
                        pp_.radius_eff.data(),
                        pp_.mass_eff.data()};

  // One pass in chunks of particles, in one parallel region. Every thread takes one contiguous range of particles,
  // about the same number of contacts for each (thread_split(); the contacts are sorted by i: a particle range is a
  // contact range).
  // For each chunk of its range it computes the contacts (i, j) with i in the chunk and the chunk's wall contacts,
  // and then sums the chunk's particles, while their contacts are still in the cache: a particle p's contacts are
  // (i, p) with i <= p and (p, j), so once the chunk holding p is done, all of them are. Only a particle with a
  // contact (i, p) whose i lies in an earlier thread's range (kept per particle in first_i_) must wait for that
  // thread: it is summed after the one barrier by its own thread. When all those i lie in the thread just before
  // (the usual case: the ranges follow the space order of spatial_sort), that thread sums those leading contacts
  // before the barrier, and the particle's own thread goes on from there (leading_), so each thread reads its own
  // contacts and writes its own particles, where sharing the waiting particles out pulled contacts and particle
  // state from one core's cache to the other's and back at the next drift. Each contact and each sum does the same
  // arithmetic in the same order as in any other split, so the result depends neither on the thread count nor on
  // the split (balance_threads() moves it by timings). The sum also kicks the particle, which is safe: later
  // chunks, and other threads before the barrier, read only particles not yet summed.
  constexpr std::size_t kChunk = 1024;
  balance_threads();
  if (deferred_.size() < static_cast<std::size_t>(omp_get_max_threads())) {
    deferred_.resize(static_cast<std::size_t>(omp_get_max_threads()));
    leading_.resize(static_cast<std::size_t>(omp_get_max_threads()));
  }
  const std::size_t wall_blocks = (pw_.size() + kWallBlock - 1) / kWallBlock;
  if (wall_load_.size() < wall_blocks * walls.size()) wall_load_.resize(wall_blocks * walls.size());
#pragma omp parallel if (n > kParallelMin)
  {
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t b = thread_split(t, nt), e = thread_split(t + 1, nt);
    const double start = omp_get_wtime();
    const std::size_t b_prev = t > 0 ? thread_split(t - 1, nt) : 0;
    std::vector<std::uint32_t>& waiting = deferred_[t];
    waiting.clear();
    for (std::size_t p0 = b; p0 < e; p0 += kChunk) {
      const std::size_t p1 = std::min(e, p0 + kChunk);
      pair_range(batch, pp_start_[p0], pp_start_[p1]);
      wall_range(wall_start_[p0], wall_start_[p1]);
      for (std::size_t p = p0; p < p1; ++p) {
        const std::uint32_t fi = first_i_[p];
        if (fi >= b)
          sum_particle(p, kick);
        else if (fi < b_prev)
          waiting.push_back(static_cast<std::uint32_t>(p));
        // else: thread t - 1 sums its leading entries (below), and this thread the rest after the barrier.
      }
    }
    if (t + 1 < nt) {
      // The next thread's particles whose partners before its range all lie in this one's: their leading sums, over
      // contacts this thread has just computed. Thread t + 1 finishes them after the barrier, so that neither thread
      // reads the other's contacts and particles piecemeal.
      std::vector<LeadingSum>& out = leading_[t + 1];
      out.clear();
      const std::uint32_t* __restrict ADJ = adj_.data();
      const std::uint32_t* __restrict PI = pp_.i.data();
      const std::size_t e_next = thread_split(t + 2, nt);
      for (std::size_t p = e; p < e_next; ++p) {
        const std::uint32_t fi = first_i_[p];
        if (fi < b || fi >= e) continue;
        // Its entries as j come first, by i: the leading ones end at the first i of this thread's successor.
        std::uint32_t s = adj_start_[p];
        while (s < adj_start_[p + 1] && (ADJ[s] & 1u) && PI[ADJ[s] >> 1] < e) ++s;
        Vec3 f = P.mass[p] * weight_g_, tq = Vec3::Zero();
        add_entries(adj_start_[p], s, f, tq);
        out.push_back(LeadingSum{static_cast<std::uint32_t>(p), s, f, tq});
      }
    }
    // The wall-load blocks that start in this thread's wall contacts: those that end in them now, while their
    // contacts are in the cache; one that reaches into the next thread's after the barrier.
    const std::size_t w1 = wall_start_[e];
    std::size_t block = (wall_start_[b] + kWallBlock - 1) / kWallBlock;
    for (; (block + 1) * kWallBlock <= w1 || (block * kWallBlock < w1 && w1 == pw_.size()); ++block)
      wall_block_sums(block);
    const bool straddles = block * kWallBlock < w1;
    if (thread_clock_.size() == nt && split_.size() == nt + 1) {  // timings for balance_threads(), never results
      thread_clock_[t].seconds += omp_get_wtime() - start;
      thread_clock_[t].work += static_cast<double>(pp_start_[e] - pp_start_[b] + (e - b));
    }
    if (nt > 1) {
#pragma omp barrier
      // Every contact is done now: the particles that waited for an earlier thread's contacts, each by its own thread.
      // Another core has just read their position, velocity and spin, so their lines are taken back ahead of the
      // kick's stores and of the next drift's (a write prefetch invalidates the other core's copies early), and the
      // leading sums, written by the other core, are fetched further ahead.
      constexpr std::size_t kPrefetch = 16, kPrefetchLead = 32;
      const std::vector<LeadingSum>& lead = leading_[t];
      const std::size_t nl = lead.size();
      for (std::size_t q = 0; q < std::min(nl, kPrefetchLead); ++q) __builtin_prefetch(&lead[q], 0);
      for (std::size_t q = 0; q < nl; ++q) {
        if (q + kPrefetchLead < nl) __builtin_prefetch(&lead[q + kPrefetchLead], 0);
        if (q + kPrefetch < nl) {
          const std::uint32_t ahead = lead[q + kPrefetch].p;
          prefetch_vec3_for_write(&P.v[ahead]);
          prefetch_vec3_for_write(&P.omega[ahead]);
          prefetch_vec3_for_write(&P.x[ahead]);
        }
        sum_particle_from(lead[q].p, lead[q].s, lead[q].f, lead[q].t, kick);
      }
      for (const std::uint32_t p : waiting) sum_particle(p, kick);
    }
    if (straddles) wall_block_sums(block);
  }

  // Wall loads: the blocks' sums (above) added up in block order, so that they do not depend on the thread count.
  const std::size_t nw = walls.size();
  for (Wall& w : walls) {
    w.force.setZero();
    w.torque.setZero();
    w.stiffness = 0.0;
    w.damping = 0.0;
    w.contacts = 0;
  }
  for (std::size_t m = 0; m < wall_blocks; ++m)
    for (std::size_t j = 0; j < nw; ++j) {
      const WallLoad& L = wall_load_[m * nw + j];
      if (L.contacts == 0) continue;
      Wall& w = walls[j];
      w.force -= L.force;
      w.torque += L.torque;
      w.stiffness += L.stiffness;
      w.damping += L.damping;
      w.contacts += L.contacts;
    }
}

void World::wall_block_sums(std::size_t m) {
  // The loads of the wall contacts of block m, per wall, in contact order. Summed by the thread that computed
  // (most of) them: the contact data stay in its core's cache, where one sum after the region by one thread would
  // pull every other thread's wall contacts across.
  const std::size_t nw = walls.size();
  WallLoad* L = wall_load_.data() + m * nw;
  for (std::size_t j = 0; j < nw; ++j) L[j] = WallLoad{};
  const std::size_t k1 = std::min(pw_.size(), (m + 1) * kWallBlock);
  for (std::size_t k = m * kWallBlock; k < k1; ++k) {
    if (pw_.active[k] != 1) continue;
    WallLoad& l = L[pw_.j[k]];
    l.force += pw_.force[k];
    l.torque += pw_.torque_j[k];
    l.stiffness += pw_.stiffness[k];
    l.damping += pw_.damping[k];
    ++l.contacts;
  }
}

double World::kick_drift() {
  const std::size_t n = particles.size();
  if (n == 0) return 0.0;
  double d2max = 0.0;
  // Each thread takes one contiguous block, handed to the vectorised loop (world/integrate.cpp): the same block as in
  // compute_forces, so that a particle's state stays in the cache of the core that uses it.
#pragma omp parallel reduction(max : d2max) if (n > kParallelMin)
  {
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
    // Not timed for balance_threads(): the drift ends at its own barrier, so evening out the two phases' sum would
    // leave each imbalanced; the force phase weighs ten times more.
    d2max = kick_drift_range(particles, x_ref_.data(), thread_split(t, nt), thread_split(t + 1, nt), 0.5 * dt_, dt_);
  }
  return d2max;
}

void World::update_servos() {
  for (Wall& w : walls)
    for (MotionComponent& m : w.motion.components) {
      if (m.kind != MotionComponent::Kind::Servo) continue;
      if (!m.active(time_)) {
        m.servo_velocity = 0.0;
        continue;
      }
      const double ramp = m.ramp > 0.0 ? std::min(1.0, (time_ - m.start) / m.ramp) : 1.0;
      const double target = m.target_force * ramp;
      const double reaction = -w.force.dot(m.direction);
      // Automatic gain: move a fraction alpha of the way to the target in one step, judged by how the contact
      // forces answer a wall displacement within one step: stiffness plus damping over dt.
      const double k_step = w.stiffness + w.damping / dt_;
      const double gain = m.gain > 0.0 ? m.gain : (k_step > 0.0 ? m.alpha / (k_step * dt_) : 1e300);
      m.servo_velocity = std::clamp(gain * (target - reaction), -m.max_velocity, m.max_velocity);
    }
}

void World::step() {
  // Velocity Verlet: half kick and drift in one pass, forces at the new positions, the second half kick fused with
  // the force sums.
  const double d2max = kick_drift();
  for (Wall& w : walls)
    for (MotionComponent& m : w.motion.components)
      if (m.kind == MotionComponent::Kind::Servo) m.servo_offset += m.servo_velocity * dt_;
  time_ += dt_;
  ++steps_;
  for (Wall& w : walls) w.update_pose(time_);
  if (lists_stale_ || needs_rebuild(d2max)) rebuild_lists();
  compute_forces(true);
  update_servos();
}

std::size_t World::active_contacts() const {
  std::size_t c = 0;
  for (auto a : pp_.active) c += a == 1;
  for (auto a : pw_.active) c += a == 1;
  return c;
}

Energy World::energy() const {
  Energy e;
  const Particles& P = particles;
  for (std::size_t p = 0; p < P.size(); ++p) {
    e.kinetic += 0.5 * P.mass[p] * P.v[p].squaredNorm();
    e.rotational += 0.5 * P.inertia[p].dot(P.omega[p].cwiseProduct(P.omega[p]));
    e.potential -= true_mass(p) * settings.gravity.dot(P.x[p]);
  }
  for (double v : pp_.energy) e.elastic += v;
  for (double v : pw_.energy) e.elastic += v;
  return e;
}

std::string World::stability_problem(double max_overlap) const {
  const Particles& P = particles;
  const char* cause =
      "the time step is likely too large for the contact stiffness (use dt = \"auto\" or a smaller "
      "dt_safety), or a wall moves too fast or is too soft";
  for (std::size_t p = 0; p < P.size(); ++p) {
    if (!P.x[p].allFinite() || !P.v[p].allFinite() || !P.omega[p].allFinite())
      return fmt::format("particle {} has a non-finite state at t = {:.9g} s (position [{}, {}, {}]); {}", P.id[p],
                         time_, P.x[p].x(), P.x[p].y(), P.x[p].z(), cause);
    if ((P.x[p].array() < domain_lo_.array()).any() || (P.x[p].array() > domain_hi_.array()).any())
      return fmt::format(
          "particle {} has left all walls by far at t = {:.9g} s (position [{:.6g}, {:.6g}, {:.6g}]); "
          "it was likely shot out through a wall: {}",
          P.id[p], time_, P.x[p].x(), P.x[p].y(), P.x[p].z(), cause);
  }
  // Which particle it is, for the user: its material and size.
  const auto material_of = [&](std::uint32_t p) -> const std::string& {
    return materials[static_cast<std::size_t>(P.material[p])].name;
  };
  const auto who = [&](std::uint32_t p) {
    return fmt::format("{}, radius {:.4g} mm", material_of(p), 1e3 * P.radius[p]);
  };
  for (std::size_t k = 0; k < pp_.size(); ++k) {
    if (pp_.active[k] != 1) continue;
    const std::uint32_t i = pp_.i[k], j = pp_.j[k];
    const double d = P.radius[i] + P.radius[j] - (P.x[j] - P.x[i]).norm(), rmin = std::min(P.radius[i], P.radius[j]);
    if (d > max_overlap * rmin) {
      // A contact pressed this far is mostly one too soft for the load it carries (the time step is set from the
      // stiffness, so a stable step does not prevent it): name its law and materials, then the other causes.
      const ContactLaw* law = interactions.get(P.material[i], P.material[j]);
      return fmt::format(
          "particles {} ({}) and {} ({}) overlap by {:.4g} m ({:.0f} % of the smaller radius, limit "
          "{:.0f} %) at t = {:.9g} s near [{:.6g}, {:.6g}, {:.6g}]; the {} contact between {} and {} is "
          "likely too soft for the load it carries (stiffen that interaction or its materials), or {}",
          P.id[i], who(i), P.id[j], who(j), d, 100.0 * d / rmin, 100.0 * max_overlap, time_, P.x[i].x(), P.x[i].y(),
          P.x[i].z(), law ? law->name() : std::string_view("unknown"), material_of(i), material_of(j), cause);
    }
  }
  for (std::size_t k = 0; k < pw_.size(); ++k) {
    if (pw_.active[k] != 1) continue;
    const std::uint32_t i = pw_.i[k];
    double d;
    Vec3 n;
    if (walls[pw_.j[k]].probe(P.x[i], P.radius[i], 0.0, d, n) && d > max_overlap * P.radius[i])
      return fmt::format(
          "particle {} ({}) overlaps wall \"{}\" by {:.4g} m ({:.0f} % of its radius, limit {:.0f} %) "
          "at t = {:.9g} s (position [{:.6g}, {:.6g}, {:.6g}]); {}",
          P.id[i], who(i), walls[pw_.j[k]].name, d, 100.0 * d / P.radius[i], 100.0 * max_overlap, time_, P.x[i].x(),
          P.x[i].y(), P.x[i].z(), cause);
  }
  return {};
}

void World::check_finite() const {
  // No overlap limit: only non-finite states and run-away particles.
  if (const std::string problem = stability_problem(std::numeric_limits<double>::infinity()); !problem.empty())
    throw SimulationError(problem);
}

}  // namespace pavedem
