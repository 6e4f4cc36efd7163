// The readers of the scene's own tables (io/scene.cpp calls them in order; a scenario's tables are read by the
// scenario, scenarios/registry.hpp). Every problem is recorded in the section's diagnostics, with file, line and key.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pavedem/config/section.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem::io::detail {

/// No scene key has more than a few parts (wall.motion.type): a longer dotted key is refused before parsing.
constexpr int kMaxKeyParts = 32;
/// The line of the first key of `text` with more than kMaxKeyParts parts, or 0.
int overlong_key_line(const std::string& text);
/// Applies one `--set key=value` to the parsed scene.
void apply_override(toml::table& root, const std::string& spec);

/// [[material]]: appends the materials to `world`; `binder_keys` gets, per material, the line and key path of its
/// binder_content (for the whole-scene check that needs the particles).
void read_materials(config::Section& top, World& world, std::vector<std::pair<int, std::string>>& binder_keys);
/// [[interaction]]: a contact law per pair of materials.
void read_interactions(config::Section& top, World& world);
/// [[wall]] number `index` with its [[wall.motion]] components.
void read_wall(config::Section& s, std::size_t index, World& world, const std::filesystem::path& base);
/// Why a sphere of radius r (m) and this density cannot be simulated, or "" when it can.
std::string sphere_problem(double r, double density);
/// [[sphere]]: one sphere.
void read_sphere(config::Section& s, World& world);
/// [[spheres_from_file]]: spheres from a text file of x y z [radius] lines, relative to `base`.
void read_sphere_file(config::Section& s, World& world, const std::filesystem::path& base);
/// [[fill]] number `index`: random spheres in a region, placed only when `can_place` (a clean scene so far).
void read_fill(config::Section& s, std::size_t index, World& world, std::uint64_t seed, bool can_place);

}  // namespace pavedem::io::detail
