// pavedem_micro: Google Benchmark micro-benchmarks of the engine's hot kernels, through the library's public API and
// its detail::set_hand_kernels switch (docs/benchmarks.md, "Micro-benchmarks"). Built by bench/CMakeLists.txt when
// Google Benchmark is installed.
//
//   pavedem_micro [--benchmark_filter=REGEX] [--benchmark_min_time=0.5] ...   (one OpenMP thread unless
//                                                                            OMP_NUM_THREADS is set)
//
// What is timed, and what it stands for in World::step():
//   Neighbor/*      NeighborSearch::particle_pairs on random, non-overlapping clouds (random_fill, ~30 % solid):
//                   d = 4 mm spheres ("mono") and a 10:1 mix of radii 0.95-9.5 mm, equal volume per size ("poly");
//                   cell lists against the O(N^2) brute force at small N. Extra distance 0.4 mm (the default skin
//                   of the dense bed). Particles in Morton order, as the engine keeps them (*_Unsorted: in
//                   random_fill's random order). This is step 4 (a rebuild).
//   PairBatch/*     HertzMindlinLaw::pair_batch over every candidate pair of a settled bed: the contact force loop
//                   of step 5 (geometry, Hertz-Mindlin with tangential history, per-contact results), without the
//                   per-particle accumulation, which the public API does not expose. PairBatch_HertzMindlin runs
//                   the kernel the engine picks (the AVX-512 intrinsics of contact/hertz_avx512.cpp where the
//                   processor has them); PairBatch_HertzMindlinLoop switches that off (detail::set_hand_kernels):
//                   the vectoriser's loop of contact/hertz_kernel.cpp, which gives the same bits.
//                   PairBatch_HertzMindlinCached gives the AVX-512 kernel each contact's R* and m* as the engine
//                   does (PairBatch::radius_eff, mass_eff, kept by World::rebuild_lists); the other two compute
//                   them from the particles' radii and masses.
//   StepFree/*      World::step() on spheres far apart, no walls, no gravity: no contacts and no rebuilds, so it
//                   times the integration (half kicks, drift, rotation), the rebuild test and the empty force pass.
//   WallContacts/*  World::step() on spheres resting apart on a floor, one wall contact each and no loaded pair: the
//                   analytic plane (Plane) against the same floor as a triangle mesh (Mesh), two triangles a sphere.
//                   Items are wall contacts: the ratio of the two is what a mesh contact costs against a plane's.
//   StepBed/*       World::step() on a settled bed of d = 4 mm spheres in a box with five walls (the dense bed's
//                   material and law, dt = 2e-6 s): the whole step. StepBed - StepFree - PairBatch is roughly the
//                   accumulation, the wall contacts and the occasional rebuild.
// Items per second are particles (Neighbor, Step*) or candidate pairs (PairBatch). Worlds and clouds are built once
// per size and reused; building a settled bed takes a few seconds (it is settled with local damping at the
// automatic time step, then re-initialised at dt = 2e-6 s without damping).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pavedem/geometry/shapes.hpp"
#include "pavedem/contact/hertz_hand.hpp"
#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/core/rng.hpp"
#include "pavedem/neighbor/neighbor.hpp"
#include "pavedem/scenario/fill.hpp"
#include "pavedem/world/world.hpp"

using namespace pavedem;

namespace {

constexpr double kR = 0.002;     // m, dense-bed radius
constexpr double kExtra = 4e-4;  // m, neighbour distance beyond touching (the dense bed's default skin)
constexpr double kSolid = 0.30;  // solid fraction of the clouds

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> r;
};

/// A random, non-overlapping cloud of about n spheres in a cube. poly: radii 0.95, 1.9, 4.7, 9.5 mm with equal volume
/// fractions (the 10:1 cloud of tests/test_engine.cpp, most spheres small).
const Cloud& cloud(bool poly, std::size_t n) {
  static std::map<std::pair<bool, std::size_t>, Cloud> cache;
  auto it = cache.find({poly, n});
  if (it != cache.end()) return it->second;
  Rng rng(7 + n);
  RadiusDistribution d;
  if (poly) {
    d.kind = RadiusDistribution::Kind::Discrete;
    d.values = {0.00095, 0.0019, 0.0047, 0.0095};
    d.fractions = {0.25, 0.25, 0.25, 0.25};
    d.by_volume = true;
  } else {
    d.kind = RadiusDistribution::Kind::Constant;
    d.value = kR;
  }
  Cloud c;
  c.r = d.draw(n, rng);
  double v = 0.0;
  for (double r : c.r) v += 4.0 / 3.0 * kPi * r * r * r;
  FillRegion box;
  box.min = Vec3::Zero();
  box.max = Vec3::Constant(std::cbrt(v / kSolid));
  c.x = random_fill(box, c.r, {}, {}, rng);
  c.r.resize(c.x.size());
  return cache.emplace(std::make_pair(poly, n), std::move(c)).first->second;
}

std::uint64_t spread3(std::uint64_t v) {  // the low 21 bits of v, two zero bits between each
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

/// The cloud renumbered along a Morton curve of cells of one mean diameter, as World renumbered its particles every
/// 20 neighbour-list rebuilds until 2026-12-21 (`SpatialOrder::Morton`; it now numbers them in slabs, which gives a
/// kernel on a cloud this size the same locality): random_fill returns spheres largest first, in random places,
/// which is a worst case for memory access that the engine never runs (the *_Unsorted benchmarks keep that order,
/// to show the difference).
const Cloud& sorted_cloud(bool poly, std::size_t n) {
  static std::map<std::pair<bool, std::size_t>, Cloud> cache;
  auto it = cache.find({poly, n});
  if (it != cache.end()) return it->second;
  const Cloud& c = cloud(poly, n);
  double rs = 0.0;
  for (double r : c.r) rs += r;
  const double h = 2.0 * rs / static_cast<double>(c.r.size());
  std::vector<std::pair<std::uint64_t, std::uint32_t>> code(c.x.size());
  for (std::size_t p = 0; p < c.x.size(); ++p) {
    const Vec3 q = c.x[p] / h;  // the cloud's box starts at the origin
    code[p] = {spread3(static_cast<std::uint64_t>(q.x())) | spread3(static_cast<std::uint64_t>(q.y())) << 1 |
                   spread3(static_cast<std::uint64_t>(q.z())) << 2,
               static_cast<std::uint32_t>(p)};
  }
  std::sort(code.begin(), code.end());
  Cloud s;
  for (const auto& [key, p] : code) s.x.push_back(c.x[p]), s.r.push_back(c.r[p]);
  return cache.emplace(std::make_pair(poly, n), std::move(s)).first->second;
}

void add_glass(World& w) {
  w.materials.push_back(Material{"glass", 2500, 5e7, 0.25});
  w.interactions.resize(1);
  w.interactions.set(0, 0, std::make_unique<HertzMindlinLaw>(w.materials[0], w.materials[0], 0.5, 0.5));
}

Wall plane(const Vec3& point, const Vec3& normal) {
  Wall w;
  w.shape = WallShape::Plane;
  w.point0 = w.point = point;
  w.axis0 = w.axis = normal.normalized();
  w.material = 0;
  return w;
}

/// A settled bed of n d = 4 mm spheres: poured from a 30 mm high random fill (30 % solid) into a square box with five
/// walls, settled for 0.06 s with local damping 0.5 at 0.2 x the critical step, then re-initialised at dt = 2e-6 s
/// without damping, as the dense bed runs.
World& settled_bed(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<World>> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return *it->second;
  auto w = std::make_unique<World>();
  add_glass(*w);
  const double h = 0.03;
  const double L = std::sqrt(static_cast<double>(n) * 4.0 / 3.0 * kPi * kR * kR * kR / (kSolid * h));
  w->walls = {plane(Vec3(0, 0, 0), Vec3::UnitZ()), plane(Vec3(0, 0, 0), Vec3::UnitX()),
              plane(Vec3(L, 0, 0), -Vec3::UnitX()), plane(Vec3(0, 0, 0), Vec3::UnitY()),
              plane(Vec3(0, L, 0), -Vec3::UnitY())};
  Rng rng(11);
  FillRegion box;
  box.min = Vec3::Zero();
  box.max = Vec3(L, L, h);
  const std::vector<double> r(n, kR);
  const auto x = random_fill(box, r, {}, {}, rng);
  for (const Vec3& p : x) w->particles.add_sphere(p, kR, 2500, 0);
  w->settings.local_damping = 0.5;
  w->initialize(0.2 * w->critical_time_step());
  while (w->time() < 0.06) w->step();
  w->settings.local_damping = 0.0;
  w->initialize(2e-6);
  for (int s = 0; s < 200; ++s) w->step();
  return *cache.emplace(n, std::move(w)).first->second;
}

/// n d = 4 mm spheres on a cubic lattice of spacing 4 d, no walls, no gravity, slow random velocities.
World& free_world(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<World>> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return *it->second;
  auto w = std::make_unique<World>();
  add_glass(*w);
  w->settings.gravity = Vec3::Zero();
  const std::size_t side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  Rng rng(5);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 p(static_cast<double>(k % side), static_cast<double>(k / side % side),
                 static_cast<double>(k / (side * side)));
    const Vec3 v(rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3));
    w->particles.add_sphere(p * 8.0 * kR, kR, 2500, 0, v, v * 100.0);
  }
  w->initialize(2e-6);
  return *cache.emplace(n, std::move(w)).first->second;
}

// ---- neighbour build ----------------------------------------------------------------------------------------------
void neighbor(benchmark::State& st, bool poly, NeighborMethod method, bool sorted = true) {
  const std::size_t n = static_cast<std::size_t>(st.range(0));
  const Cloud& c = sorted ? sorted_cloud(poly, n) : cloud(poly, n);
  NeighborSearch search;
  std::vector<PairKey> out;
  search.particle_pairs(method, c.x, c.r, kExtra, out);  // warm: buffers sized
  for (auto _ : st) {
    search.particle_pairs(method, c.x, c.r, kExtra, out);
    benchmark::DoNotOptimize(out.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(c.x.size()));
  st.counters["particles"] = static_cast<double>(c.x.size());
  st.counters["pairs_per_particle"] = static_cast<double>(out.size()) / static_cast<double>(c.x.size());
  if (method == NeighborMethod::Cells) st.counters["cells"] = static_cast<double>(search.cell_count());
}
void BM_Neighbor_Cells_Mono(benchmark::State& st) { neighbor(st, false, NeighborMethod::Cells); }
void BM_Neighbor_Cells_Poly10(benchmark::State& st) { neighbor(st, true, NeighborMethod::Cells); }
void BM_Neighbor_Cells_Mono_Unsorted(benchmark::State& st) { neighbor(st, false, NeighborMethod::Cells, false); }
void BM_Neighbor_Brute_Mono(benchmark::State& st) { neighbor(st, false, NeighborMethod::Brute); }
void BM_Neighbor_Brute_Poly10(benchmark::State& st) { neighbor(st, true, NeighborMethod::Brute); }
BENCHMARK(BM_Neighbor_Cells_Mono)->Arg(1000)->Arg(3000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Neighbor_Cells_Poly10)->Arg(1000)->Arg(3000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Neighbor_Cells_Mono_Unsorted)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Neighbor_Brute_Mono)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Neighbor_Brute_Poly10)->Arg(1000)->Arg(3000)->Unit(benchmark::kMicrosecond);

// ---- contact force loop -------------------------------------------------------------------------------------------
// The candidate pairs and their tangential history are copied out of a settled bed; the law's batch kernel then
// evaluates them all against the bed's particle state, writing into arrays of our own, as compute_forces() does.
// The history keeps accumulating from call to call, as it would over as many steps of a resting bed.
void pair_batch(benchmark::State& st, bool hand, bool cached = false) {
  World& w = settled_bed(static_cast<std::size_t>(st.range(0)));
  const ContactSet& cs = w.particle_contacts();
  const std::size_t m = cs.size();
  std::vector<std::uint32_t> ci(cs.i), cj(cs.j);
  std::vector<double> hist(cs.history);
  std::vector<Vec3> force(m), ti(m), tj(m);
  std::vector<double> fn(m), en(m);  // no stiffness or damping: compute_forces() asks for none on particle pairs
  std::vector<std::uint8_t> active(cs.active);
  const Particles& P = w.particles;
  PairBatch b{.x = P.x.data(),
              .v = P.v.data(),
              .omega = P.omega.data(),
              .radius = P.radius.data(),
              .mass = P.mass.data(),
              .i = ci.data(),
              .j = cj.data(),
              .history = hist.data(),
              .stride = cs.stride,
              .force = force.data(),
              .torque_i = ti.data(),
              .torque_j = tj.data(),
              .normal_force = fn.data(),
              .stiffness = nullptr,
              .damping = nullptr,
              .energy = en.data(),
              .active = active.data(),
              .dt = w.dt()};
  if (cached) {
    b.radius_eff = cs.radius_eff.data();
    b.mass_eff = cs.mass_eff.data();
  }
  const ContactLaw& law = *w.interactions.laws().at(0);
  detail::set_hand_kernels(hand);
  for (auto _ : st) {
    law.pair_batch(b, 0, m);
    benchmark::DoNotOptimize(force.data());
    benchmark::ClobberMemory();
  }
  detail::set_hand_kernels(true);
  st.counters["hand"] = hand && detail::hand_hertz_available() ? 1.0 : 0.0;
  std::size_t loaded = 0;
  for (std::uint8_t a : active) loaded += a == 1;
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(m));
  st.counters["particles"] = static_cast<double>(P.size());
  st.counters["pairs"] = static_cast<double>(m);
  st.counters["loaded_share"] = m ? static_cast<double>(loaded) / static_cast<double>(m) : 0.0;
}
void BM_PairBatch_HertzMindlin(benchmark::State& st) { pair_batch(st, true); }
void BM_PairBatch_HertzMindlinLoop(benchmark::State& st) { pair_batch(st, false); }
void BM_PairBatch_HertzMindlinCached(benchmark::State& st) { pair_batch(st, true, true); }
BENCHMARK(BM_PairBatch_HertzMindlinCached)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairBatch_HertzMindlin)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PairBatch_HertzMindlinLoop)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMicrosecond);

// ---- whole steps ----------------------------------------------------------------------------------------------------
void step_counters(benchmark::State& st, World& w, std::uint64_t rebuilds0) {
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(w.particles.size()));
  st.counters["particles"] = static_cast<double>(w.particles.size());
  st.counters["pairs_per_particle"] =
      static_cast<double>(w.particle_contacts().size()) / static_cast<double>(w.particles.size());
  st.counters["loaded_per_particle"] =
      static_cast<double>(w.active_contacts()) / static_cast<double>(w.particles.size());
  st.counters["rebuilds"] = static_cast<double>(w.rebuilds() - rebuilds0);
}
void BM_StepFree(benchmark::State& st) {
  World& w = free_world(static_cast<std::size_t>(st.range(0)));
  const std::uint64_t r0 = w.rebuilds();
  for (auto _ : st) w.step();
  step_counters(st, w, r0);
}
void BM_StepBed(benchmark::State& st) {
  World& w = settled_bed(static_cast<std::size_t>(st.range(0)));
  const std::uint64_t r0 = w.rebuilds();
  for (auto _ : st) w.step();
  step_counters(st, w, r0);
}
BENCHMARK(BM_StepFree)->Arg(2000)->Arg(10000)->Arg(30000)->Arg(200000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepBed)->Arg(2000)->Arg(10000)->Arg(30000)->Unit(benchmark::kMicrosecond);

// ---- wall contacts: analytic plane against mesh ------------------------------------------------------------------
/// n d = 4 mm spheres resting on a floor, on a square lattice of spacing 1.5 d (no two touch): every sphere has one
/// wall contact and no loaded pair. The floor is the analytic plane or (mesh) the same plane as a mesh of 2 x cells
/// x cells triangles over the lattice, about two triangles per sphere. Settled for 0.02 s with local damping.
World& floor_world(std::size_t n, bool mesh) {
  static std::map<std::pair<std::size_t, bool>, std::unique_ptr<World>> cache;
  auto it = cache.find({n, mesh});
  if (it != cache.end()) return *it->second;
  auto w = std::make_unique<World>();
  add_glass(*w);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const double a = 1.5 * 2.0 * kR, L = side * a;
  if (mesh) {
    Wall f;
    f.shape = WallShape::Mesh;
    TriangleMesh m = rectangle_mesh(L, L, side, side);
    m.transform(1.0, Vec3::Zero(), Vec3(0.5 * L, 0.5 * L, 0.0));
    f.mesh = std::make_shared<const MeshWallShape>(std::move(m));
    f.material = 0;
    w->walls = {f};
  } else {
    w->walls = {plane(Vec3::Zero(), Vec3::UnitZ())};
  }
  for (std::size_t p = 0; p < n; ++p)
    w->particles.add_sphere(
        Vec3((0.37 + static_cast<double>(p % side)) * a, (0.61 + static_cast<double>(p / side)) * a, kR), kR, 2500, 0);
  w->settings.local_damping = 0.5;
  w->initialize(2e-6);
  while (w->time() < 0.02) w->step();
  w->settings.local_damping = 0.0;
  w->initialize(2e-6);
  return *cache.emplace(std::make_pair(n, mesh), std::move(w)).first->second;
}
void wall_contacts(benchmark::State& st, bool mesh) {
  World& w = floor_world(static_cast<std::size_t>(st.range(0)), mesh);
  for (auto _ : st) w.step();
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(w.wall_contacts().size()));
  st.counters["wall_contacts"] = static_cast<double>(w.wall_contacts().size());
  st.counters["loaded"] = static_cast<double>(w.active_contacts());
}
void BM_WallContacts_Plane(benchmark::State& st) { wall_contacts(st, false); }
void BM_WallContacts_Mesh(benchmark::State& st) { wall_contacts(st, true); }
BENCHMARK(BM_WallContacts_Plane)->Arg(2500)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WallContacts_Mesh)->Arg(2500)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (!std::getenv("OMP_NUM_THREADS")) omp_set_num_threads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("omp_threads", std::to_string(omp_get_max_threads()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
