#include "pavedem/io/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "pavedem/config/section.hpp"
#include "pavedem/io/readers.hpp"
#include "pavedem/scenarios/registry.hpp"

namespace pavedem::io {

using config::Diagnostics;
using config::Range;
using config::Section;
namespace fs = std::filesystem;

std::size_t Scene::steps() const { return static_cast<std::size_t>(std::ceil(duration / dt - 1e-9)); }

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides, const std::string* text) {
  Scene scene;
  scene.file = path;
  scene.overrides = overrides;
  if (text) {
    scene.text = *text;
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(fmt::format("{}: cannot open the scene file", path));
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: is a folder, not a scene file", path));
    scene.text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (const int line = detail::overlong_key_line(scene.text))
    throw InputError(
        fmt::format("{}:{}: a dotted key of more than {} parts (scene keys have a few, e.g. "
                    "wall.motion.type)",
                    path, line, detail::kMaxKeyParts));
  toml::table root;
  try {
    root = toml::parse(scene.text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: {}", path, e.source().begin.line, e.description()));
  }
  for (const auto& o : overrides) {
    try {
      detail::apply_override(root, o);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", path, e.what()));  // which scene the override was for
    }
  }

  Diagnostics diag(path);
  diag.set_overrides(overrides);
  Section top(&root, "", diag, 1);
  World& world = scene.world;
  SceneContext ctx{world, fs::path(path).parent_path(), 1};
  // The scenario the scene selects, if any (one at most): by its own table ([paver] reads [mix] too), else the first
  // in the registry that reads another table the scene has ([mix] alone is a gyratory specimen's, which then asks
  // for its [gyratory]).
  const ScenarioEntry* entry = nullptr;
  for (const ScenarioEntry& e : scenarios())
    if (top.has(e.name)) {
      if (entry)
        diag.error(top.line_of(e.name), e.name,
                   fmt::format("a scene runs one scenario: [{}] and [{}] cannot go together", entry->name, e.name));
      else
        entry = &e;
    }
  for (const ScenarioEntry& e : scenarios()) {
    if (entry) break;
    for (const std::string& t : e.tables)
      if (top.has(t)) {
        entry = &e;
        break;
      }
  }
  const bool scenario_table = entry && top.has(entry->name);
  // For the whole-scene checks below, which run after the sections are read.
  int dt_line = 0, ids_line = 0, duration_line = 0;
  bool every_given = false;

  // [simulation]
  {
    auto sec = top.sub("simulation");
    Section s = sec ? *sec : Section(nullptr, "simulation", diag, 1);
    if (!sec && !top.has("simulation") && !scenario_table)
      diag.error(1, "simulation", "missing [simulation] table (duration is required)");
    const bool not_a_table = !sec && top.has("simulation");  // reported by sub(): nothing in it can be read
    if ((scenario_table && !s.has("duration")) || not_a_table)
      scene.duration = std::numeric_limits<double>::quiet_NaN();  // from the scenario's settings, below
    else
      scene.duration = s.required_number("duration", Range::positive());
    dt_line = s.line_of("dt");
    duration_line = s.line_of("duration");
    if (s.has("dt") && s.table()->get("dt")->is_string()) {
      s.choice("dt", {"auto"});  // the only string allowed; anything else is reported there
      scene.dt_auto = true;
    } else if (auto dt = s.number("dt", Range::positive())) {
      scene.dt_auto = false;
      scene.dt = *dt;
    }
    scene.dt_safety = s.number("dt_safety", 0.2, Range::left_open(0.0, 1.0));
    world.settings.gravity = s.vec3("gravity").value_or(Vec3(0.0, 0.0, -9.81));
    scene.seed = static_cast<std::uint64_t>(s.integer("seed", Range::closed(0, 9.2e18)).value_or(1));
    ctx.seed = scene.seed;
    world.settings.local_damping = s.number("local_damping", 0.0, {0.0, 1.0, false, true});
    world.settings.viscous_damping = s.number("viscous_damping", 0.0, Range::non_negative());
    world.settings.skin = s.number("skin", 0.0, Range::positive());
    world.settings.density_scaling = s.number("density_scaling", 1.0, Range::closed(1.0, 1e6));
    scene.max_overlap = s.number("max_overlap", 0.5, Range::left_open(0.0, 2.0));
    auto nb = s.choice("neighbor", {"cells", "brute"});
    world.settings.neighbor = nb && *nb == "brute" ? NeighborMethod::Brute : NeighborMethod::Cells;
    s.finish();
  }
  // [output]
  {
    auto sec = top.sub("output");
    Section s = sec ? *sec : Section(nullptr, "output", diag, 1);
    const double dflt = std::isfinite(scene.duration) ? scene.duration / 100.0 : 0.0;
    every_given = s.has("every");
    scene.output.every = s.number("every", dflt, Range::positive());
    scene.output.vtk_every = s.number("vtk_every", 0.0, Range::non_negative());
    scene.output.particles = s.boolean("particles").value_or(true);
    scene.output.progress = s.boolean("progress");
    scene.output.progress_every = s.number("progress_every", 0.0, Range::positive());
    if (s.has("particle_ids")) {
      ids_line = s.line_of("particle_ids");
      if (auto ids = s.numbers("particle_ids", Range::closed(0.0, 9.2e18)))  // ids are int64
        for (double v : *ids) {
          if (v != std::floor(v)) {
            s.error("particle_ids", "ids are whole numbers");
            break;
          }
          scene.output.particle_ids.push_back(static_cast<std::int64_t>(v));
        }
    }
    s.finish();
  }
  std::vector<std::pair<int, std::string>> binder_keys;  // per material: line and key path of binder_content
  detail::read_materials(top, world, binder_keys);
  detail::read_interactions(top, world);
  // Which table made which particles, for messages about them.
  struct Origin {
    std::size_t first, count;
    std::string key;
    int line;
  };
  std::vector<Origin> origins;
  auto made = [&](std::size_t before, const Section& s) {
    if (world.particles.size() > before)
      origins.push_back({before, world.particles.size() - before, s.path(), s.line()});
  };
  for (Section& s : top.subs("sphere")) {
    const std::size_t before = world.particles.size();
    detail::read_sphere(s, world);
    made(before, s);
  }
  // [[spheres_from_file]]
  for (Section& s : top.subs("spheres_from_file")) {
    const std::size_t before = world.particles.size();
    detail::read_sphere_file(s, world, ctx.base);
    made(before, s);
  }
  // [[wall]]
  {
    auto walls = top.subs("wall");
    for (std::size_t k = 0; k < walls.size(); ++k) detail::read_wall(walls[k], k, world, ctx.base);
  }
  // The scenario's own tables: the specimen and the machine. Built only from a clean file.
  if (entry) {
    const std::size_t before = world.particles.size();
    std::unique_ptr<Scenario> sc = entry->read(top, ctx);
    if (sc && diag.empty()) {
      try {
        sc->build(world, scene.seed);
        scene.scenario = std::move(sc);
      } catch (const InputError& e) {
        diag.error(top.line_of(entry->particles_key), entry->particles_key, e.what());
      }
    }
    if (world.particles.size() > before)
      origins.push_back(
          {before, world.particles.size() - before, entry->particles_key, top.line_of(entry->particles_key)});
    if (scene.scenario && !std::isfinite(scene.duration)) {
      scene.duration = scene.scenario->max_duration();
      if (!every_given) scene.output.every = scene.duration / 100.0;
    }
  }
  // The components a scenario carries ([fusion]), each read by its registry entry.
  for (const ComponentEntry& c : components())
    if (auto t = top.sub(c.name))
      if (std::unique_ptr<Component> made = c.read(*t, ctx, scene.scenario.get(), scenario_table);
          made && scene.scenario)
        scene.scenario->components.push_back(std::move(made));
  // [[fill]] last: it avoids every sphere placed before it. Placement is skipped once anything is wrong.
  {
    auto fills = top.subs("fill");
    for (std::size_t k = 0; k < fills.size(); ++k) {
      const std::size_t before = world.particles.size();
      detail::read_fill(fills[k], k, world, scene.seed, diag.empty());
      made(before, fills[k]);
    }
  }
  top.finish();

  // Whole-scene checks, reported together with the errors above (so that `pavedem check` lists everything at
  // once). They judge what could be built: fills are not placed once an error is found, so the empty-scene check
  // waits for a clean file.
  if (world.particles.size() == 0 && diag.empty())
    diag.error(0, "", "the scene has no particles: add [[sphere]], [[spheres_from_file]] or [[fill]]");
  const bool clean = diag.empty();  // fills were placed
  for (const std::string& m : world.missing_interactions())
    diag.error(0, "interaction", fmt::format("no [[interaction]] for {}", m));
  for (std::size_t m = 0; m < world.materials.size() && clean; ++m)
    if (world.materials[m].binder_content > 0.0 &&
        std::find(world.particles.material.begin(), world.particles.material.end(), static_cast<int>(m)) ==
            world.particles.material.end())
      diag.error(binder_keys[m].first, binder_keys[m].second,
                 "no particle has this material, so no film thickness can be derived from the binder content; give "
                 "film_thickness (m) instead (e.g. for a wall)");
  // A sphere on the wrong side of a wall: behind a plane (walls are one-sided), or outside a mould within its
  // height (inside the solid of an outer cylinder). It would be shot out at the first step.
  {
    int reported = 0, total = 0;
    for (const Origin& o : origins)
      for (std::size_t p = o.first; p < o.first + o.count; ++p)
        for (const Wall& w : world.walls) {
          const Vec3 rel = world.particles.x[p] - w.point0;
          std::string where;
          if (w.shape == WallShape::Plane && rel.dot(w.axis0) < 0.0) where = "behind plane wall";
          if (w.shape == WallShape::Cylinder) {
            const double h = rel.dot(w.axis0), rho = (rel - h * w.axis0).norm();
            if (h >= 0.0 && h <= w.height && (w.outer ? rho < w.radius : rho > w.radius))
              where = w.outer ? "inside cylinder wall" : "outside cylinder wall";
          }
          if (where.empty()) continue;
          ++total;
          if (++reported <= 5) {
            const Vec3& x = world.particles.x[p];
            diag.error(o.line, o.key,
                       fmt::format("sphere {} (particle id {}) at [{:.6g}, {:.6g}, {:.6g}] is {} \"{}\": place it on "
                                   "the walls' inner side (a plane's normal points to where particles may be)",
                                   p - o.first, world.particles.id[p], x.x(), x.y(), x.z(), where, w.name));
          }
          break;
        }
    if (total > 5) diag.error(0, "", fmt::format("{} spheres in all are on the wrong side of a wall", total));
  }
  for (std::int64_t id : scene.output.particle_ids)
    if (id >= static_cast<std::int64_t>(world.particles.size()))
      diag.error(ids_line, "output.particle_ids",
                 fmt::format("no particle with id {} (the scene has {})", id, world.particles.size()));
  diag.throw_if_any();

  scene.dt_critical = world.critical_time_step();
  if (!(std::isfinite(scene.dt_critical) && scene.dt_critical > 0.0)) {  // e.g. youngs_modulus = 1e-320
    diag.error(dt_line, "simulation.dt",
               fmt::format("the critical time step of this scene is {} s, not a finite positive number: check the "
                           "radii, densities, Young's moduli and stiffnesses",
                           scene.dt_critical));
    diag.throw_if_any();
  }
  if (scene.dt_auto) {
    scene.dt = scene.dt_safety * scene.dt_critical;
  } else if (scene.dt > scene.dt_critical) {
    diag.error(dt_line, "simulation.dt",
               fmt::format("{:.6g} s is above the critical time step {:.6g} s of this scene (Rayleigh time or "
                           "sqrt(m/k) of the smallest particle); use dt = \"auto\" or at most {:.6g} s",
                           scene.dt, scene.dt_critical, scene.dt_safety * scene.dt_critical));
  }
  // steps() must be a count the run can reach (and that fits its integer): at most 1e15 steps.
  if (diag.empty() && !(scene.dt > 0.0 && scene.duration / scene.dt <= 1e15))
    diag.error(duration_line, "simulation.duration",
               fmt::format("{} s in steps of {:.6g} s is more than 1e15 steps: shorten the duration or raise dt",
                           scene.duration, scene.dt));
  diag.throw_if_any();
  return scene;
}

std::string describe(const Scene& s) {
  const World& w = s.world;
  std::string out = fmt::format("scene {}\n", s.file);
  double rmin = 1e300, rmax = 0.0;
  for (double r : w.particles.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  out += fmt::format("  particles   {} (radius {:.4g} - {:.4g} m)\n", w.particles.size(), rmin, rmax);
  for (const auto& m : w.materials)
    out += fmt::format("  material    {}: density {} kg/m3, E {:.4g} Pa, nu {}\n", m.name, m.density, m.youngs_modulus,
                       m.poisson_ratio);
  for (int a = 0; a < w.interactions.materials(); ++a)
    for (int b = a; b < w.interactions.materials(); ++b)
      if (const ContactLaw* law = w.interactions.get(a, b))
        out += fmt::format("  interaction {} - {}: {}\n", w.materials[a].name, w.materials[b].name, law->name());
  for (const auto& wall : w.walls)
    out += fmt::format("  wall        {}: {} of material {}, {} motion component(s)\n", wall.name, wall.shape_name(),
                       w.materials[wall.material].name, wall.motion.components.size());
  if (s.scenario) {
    out += s.scenario->describe(w);
    for (const auto& c : s.scenario->components) out += c->describe();
  }
  out += fmt::format(
      "  time step   {:.6g} s ({}; critical {:.6g} s{})\n", s.dt,
      s.dt_auto ? fmt::format("auto, {} x critical", s.dt_safety) : "fixed", s.dt_critical,
      w.settings.density_scaling != 1.0
          ? fmt::format(", with the inertia scaled x{:g} (simulation.density_scaling)", w.settings.density_scaling)
          : "");
  out += fmt::format("  duration    {:.6g} s = {} steps{}\n", s.duration, s.steps(),
                     s.scenario ? " at most (the run ends when the scenario is done)" : "");
  out += fmt::format("  output      every {} s{}\n", s.output.every,
                     s.output.vtk_every > 0 ? fmt::format(", VTK every {} s", s.output.vtk_every) : "");
  return out;
}

}  // namespace pavedem::io
