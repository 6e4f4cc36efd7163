// A particle factory: spheres of a gradation inserted into a box region, without overlap, at a mass the caller
// asks for (the paver's mass rate), with an initial velocity. The gradation is met by mass as it goes: each sphere
// is of the size class furthest below its share of the mass inserted so far, its diameter drawn in that class as
// the specimen's are (mix/mix.hpp, draw_diameter). The k-th sphere's draws come from a generator seeded by the
// factory's seed and k, so the factory's state is three numbers and a run resumed from a checkpoint inserts the
// same spheres.
#pragma once

#include <cstdint>
#include <vector>

#include "pavedem/core/binary.hpp"
#include "pavedem/mix/mix.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem {

struct FactorySettings {
  std::vector<SizeClass> classes;  ///< the size classes inserted, their mass fractions summing to 1
  int material = 0;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< the region at a shift of 0, m
  Vec3 velocity = Vec3::Zero();               ///< of every sphere inserted, m/s
  int attempts = 30;                          ///< random places tried for a sphere before it waits for room
};

class ParticleFactory {
 public:
  ParticleFactory() = default;
  ParticleFactory(FactorySettings s, std::uint64_t seed);

  /// Inserts spheres, the region shifted by `shift` (m), until their mass reaches `target` (kg, as weighed) or the
  /// next one finds no room (it is next in line at the next call). `live`: the world is running
  /// (World::insert_sphere); else it is being built (World::add_sphere). Returns how many were inserted.
  int fill_to(World& w, double target, const Vec3& shift, bool live);
  /// The same into the box [lo, hi] instead of the region, trying `attempts` places per sphere (a first fill).
  int fill_box(World& w, double target, const Vec3& lo, const Vec3& hi, bool live, int attempts);
  double inserted_mass() const { return mass_; }
  std::uint64_t inserted() const { return count_; }
  /// Spheres that found no room in a call (each counts once per call).
  std::uint64_t waits() const { return waits_; }
  const FactorySettings& settings() const { return s_; }
  /// Mass inserted per class, kg.
  const std::vector<double>& class_mass() const { return class_mass_; }
  /// The smallest and largest diameter it inserts, m.
  double smallest_diameter() const;
  double largest_diameter() const;
  /// The largest mass (kg) the region holds at a solid fraction of 0.3 (a loose pour): the most one call can add.
  double capacity() const;
  void save(BinaryWriter& out) const;
  void restore(BinaryReader& in);

 private:
  /// Class and diameter of sphere number k.
  void draw(std::uint64_t k, int& cls, double& d) const;
  FactorySettings s_;
  std::uint64_t seed_ = 1, count_ = 0, waits_ = 0;
  double mass_ = 0.0;
  std::vector<double> class_mass_;
  double density_ = 0.0;  ///< true density of the material, kg/m^3
};

}  // namespace pavedem
