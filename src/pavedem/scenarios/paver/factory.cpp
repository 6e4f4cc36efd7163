#include "pavedem/scenarios/paver/factory.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace pavedem {

ParticleFactory::ParticleFactory(FactorySettings s, std::uint64_t seed)
    : s_(std::move(s)), seed_(seed), class_mass_(s_.classes.size(), 0.0) {}

void ParticleFactory::draw(std::uint64_t k, int& cls, double& d) const {
  // The class furthest below its share of what is in so far (the first one on a tie), then its diameter.
  cls = 0;
  double worst = -std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < s_.classes.size(); ++c) {
    const double deficit = s_.classes[c].mass_fraction * mass_ - class_mass_[c];
    if (s_.classes[c].mass_fraction > 0.0 && deficit > worst) worst = deficit, cls = static_cast<int>(c);
  }
  Rng rng(seed_ * 0x9E3779B97F4A7C15ull + k);
  const SizeClass& sc = s_.classes[static_cast<std::size_t>(cls)];
  d = draw_diameter(sc.d_min, sc.d_max, rng);
}

double ParticleFactory::smallest_diameter() const {
  double d = std::numeric_limits<double>::infinity();
  for (const SizeClass& c : s_.classes)
    if (c.mass_fraction > 0.0) d = std::min(d, c.d_min > 0.0 ? c.d_min : c.d_max);
  return d;
}

double ParticleFactory::largest_diameter() const {
  double d = 0.0;
  for (const SizeClass& c : s_.classes)
    if (c.mass_fraction > 0.0) d = std::max(d, c.d_max);
  return d;
}

double ParticleFactory::capacity() const { return 0.3 * density_ * (s_.hi - s_.lo).prod(); }

int ParticleFactory::fill_to(World& w, double target, const Vec3& shift, bool live) {
  return fill_box(w, target, s_.lo + shift, s_.hi + shift, live, s_.attempts);
}

int ParticleFactory::fill_box(World& w, double target, const Vec3& lo, const Vec3& hi, bool live, int attempts) {
  if (density_ == 0.0) density_ = w.materials[static_cast<std::size_t>(s_.material)].density;
  if (mass_ >= target) return 0;
  const double dmax = largest_diameter();
  // The particles that may touch a sphere placed in the region, by cell of the largest diameter.
  const double cell = std::max(dmax, 1e-9);
  auto key = [&](const Vec3& x) {
    const Vec3 c = ((x - lo) / cell).array().floor();
    return (static_cast<std::int64_t>(c.x()) + 1024) * 4194304 + (static_cast<std::int64_t>(c.y()) + 1024) * 2048 +
           (static_cast<std::int64_t>(c.z()) + 1024);
  };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  const Particles& P = w.particles;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const Vec3& x = P.x[p];
    if ((x.array() < (lo.array() - dmax)).any() || (x.array() > (hi.array() + dmax)).any()) continue;
    grid[key(x)].push_back(static_cast<std::uint32_t>(p));
  }
  auto fits = [&](const Vec3& x, double r) {
    const Vec3 c = ((x - lo) / cell).array().floor();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Vec3 n = lo + cell * (c + Vec3(dx, dy, dz)) + Vec3::Constant(0.5 * cell);
          auto it = grid.find(key(n));
          if (it == grid.end()) continue;
          for (std::uint32_t q : it->second)
            if ((P.x[q] - x).squaredNorm() < (P.radius[q] + r) * (P.radius[q] + r)) return false;
        }
    for (const Wall& wall : w.walls) {
      double overlap;
      Vec3 n;
      if (wall.probe(x, r, 0.0, overlap, n) && overlap > 0.0) return false;
    }
    return true;
  };
  int added = 0;
  while (mass_ < target) {
    int cls;
    double d;
    draw(count_, cls, d);
    const double r = 0.5 * d;
    Rng place(seed_ * 0xD1B54A32D192ED03ull + count_);
    bool placed = false;
    for (int a = 0; a < attempts && !placed; ++a) {
      Vec3 x;
      for (int k = 0; k < 3; ++k)
        x[k] = hi[k] - lo[k] > 2.0 * r ? place.uniform(lo[k] + r, hi[k] - r) : 0.5 * (lo[k] + hi[k]);
      if (!fits(x, r)) continue;
      const std::size_t p =
          live ? w.insert_sphere(x, r, s_.material, s_.velocity) : w.add_sphere(x, r, s_.material, s_.velocity);
      grid[key(x)].push_back(static_cast<std::uint32_t>(p));
      const double m = density_ * kPi / 6.0 * d * d * d;
      mass_ += m;
      class_mass_[static_cast<std::size_t>(cls)] += m;
      ++count_;
      ++added;
      placed = true;
    }
    if (!placed) {
      ++waits_;
      break;
    }
  }
  return added;
}

void ParticleFactory::save(BinaryWriter& out) const {
  out.put(count_);
  out.put(waits_);
  out.put(mass_);
  out.put(density_);
  out.put_vector(class_mass_);
}

void ParticleFactory::restore(BinaryReader& in) {
  in.get(count_);
  in.get(waits_);
  in.get(mass_);
  in.get(density_);
  in.get_vector(class_mass_);
  if (class_mass_.size() != s_.classes.size()) throw InputError("the checkpoint's factory has other size classes");
}

}  // namespace pavedem
