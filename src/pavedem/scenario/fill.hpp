// Random, non-overlapping placement of spheres in a region (random sequential addition, largest first).
#pragma once

#include <string>
#include <vector>

#include "pavedem/core/rng.hpp"
#include "pavedem/core/types.hpp"

namespace pavedem {

struct FillRegion {
  enum class Kind { Box, Cylinder } kind = Kind::Box;
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< box corners, m
  Vec3 point = Vec3::Zero();                    ///< cylinder: centre of the bottom end, m
  Vec3 axis = Vec3::UnitZ();                    ///< cylinder axis, unit
  double radius = 0.0, height = 0.0;            ///< cylinder, m
  double volume() const;
};

/// How radii are drawn: uniform in [min, max] by number, or from discrete values with fractions by number or by
/// volume (mass, for one density).
struct RadiusDistribution {
  enum class Kind { Constant, Uniform, Discrete } kind = Kind::Constant;
  double value = 0.0, min = 0.0, max = 0.0;
  std::vector<double> values, fractions;
  bool by_volume = false;
  double largest() const;
  /// `count` radii, sorted largest first.
  std::vector<double> draw(std::size_t count, Rng& rng) const;
};

/// Places spheres of the given radii (largest first) inside the region, each entirely inside it and overlapping
/// neither the others nor the `existing` spheres. Returns the centres; stops early (fewer centres than radii) when
/// a sphere cannot be placed in `max_attempts` tries.
std::vector<Vec3> random_fill(const FillRegion& region, const std::vector<double>& radii,
                              const std::vector<Vec3>& existing_x, const std::vector<double>& existing_r, Rng& rng,
                              std::size_t max_attempts = 20000);

}  // namespace pavedem
