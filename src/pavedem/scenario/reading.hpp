// What the readers of scene tables share: the scene being read (its world, folder and random seed) and the checks
// of keys that name a material or give a direction.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "pavedem/config/section.hpp"
#include "pavedem/mix/mix.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem {

struct SceneContext {
  World& world;
  std::filesystem::path base;  ///< the scene file's folder: relative paths in the scene start here
  std::uint64_t seed = 1;      ///< simulation.seed
};

/// The index of the [[material]] that `key` names, or -1 (reported: missing when `required`, unknown with the
/// nearest name).
int material_ref(config::Section& s, const std::string& key, const World& world, bool required = true);
/// The unit vector that `key` gives, or `fallback` when it is absent (the zero vector is reported).
Vec3 unit_vector(config::Section& s, const std::string& key, const Vec3& fallback);
/// The gradation and the mix's gravities of a [mix] table: fines_cutoff_mm, sieves_mm with passing_percent or
/// bins, binder_percent, aggregate_gravity, binder_gravity, gmm (docs/config.md, "[mix]"). Problems are reported
/// at their keys.
void read_gradation(config::Section& m, MixDesign& mix);
/// A path given relative to the scene's folder, made absolute from it.
std::filesystem::path scene_path(const SceneContext& ctx, const std::string& path);

}  // namespace pavedem
