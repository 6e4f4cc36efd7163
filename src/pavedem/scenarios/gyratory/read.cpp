// Reading [mix], [gyratory] and [[sensor]] (docs/config.md, "Gyratory compactor").
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "pavedem/scenarios/gyratory/compactor.hpp"

namespace pavedem {

using config::Diagnostics;
using config::Range;
using config::Section;

namespace {

/// Reads the mix design, the compactor and its sensors into `g`; returns false when something is missing or wrong
/// (reported to the diagnostics).
bool read_tables(Section& top, World& world, GyratoryCompactor& g) {
  Diagnostics& diag = top.diagnostics();
  const std::size_t errors_before = diag.errors().size();
  if (!top.has("mix") && !top.has("gyratory")) {
    diag.error(top.line_of("sensor"), "sensor", "sensors belong to a gyratory specimen: add [mix] and [gyratory]");
    top.touch("sensor");
    return false;
  }
  auto msec = top.sub("mix");
  auto gsec = top.sub("gyratory");
  if (!msec || !gsec) {
    if (!top.has("mix"))
      diag.error(top.line_of("gyratory"), "mix", "[gyratory] needs a [mix] table: the mix design of the specimen");
    if (!top.has("gyratory"))
      diag.error(top.line_of("mix"), "gyratory",
                 "[mix] needs a [gyratory] table: the mould and the compactor's settings");
    top.touch("sensor");  // the lonely table's own keys are not judged
    return false;
  }
  Section& m = *msec;
  Section& c = *gsec;
  MixDesign& mix = g.mix;
  GyratorySettings& st = g.settings;

  // The compactor first: the mould limits the mix.
  st.material = material_ref(c, "material", world);
  st.radius = 0.5 * c.number("diameter", 0.15, Range::positive());
  st.mould_height = c.number("mould_height", 0.25, Range::positive());
  st.angle = c.number("angle_deg", 1.25, Range::closed(0.0, 10.0)) * kPi / 180.0;
  st.rpm = c.number("rpm", 30.0, Range::positive());
  st.speed_up = c.number("speed_up", 1.0, Range::closed(1.0, 1e4));
  st.pressure = c.number("pressure", 600e3, Range::positive());
  auto ram = c.choice("ram", {"top", "bottom"});
  st.ram_top = !ram || *ram == "top";
  st.gyrations = static_cast<int>(c.integer("gyrations", Range::closed(1, 100000)).value_or(100));
  if (c.has("pivot") && !c.table()->get("pivot")->is_string()) {
    st.pivot = GyratorySettings::Pivot::Height;
    st.pivot_height = c.number("pivot", 0.0, Range::any());
  } else {
    auto pivot = c.choice("pivot", {"top", "bottom"});
    st.pivot = pivot && *pivot == "bottom" ? GyratorySettings::Pivot::Bottom : GyratorySettings::Pivot::Top;
  }
  auto plates = c.choice("plates", {"follow", "fixed"});
  st.plates_follow = !plates || *plates == "follow";
  st.pressure_ramp = c.number("pressure_ramp", 0.05, Range::positive());
  st.load_max = c.number("load_max", 0.5, Range::non_negative());
  st.angle_ramp = c.number("angle_ramp", 1.0, Range::non_negative());
  st.settle_ke = c.number("settle_ke", 1e-4, Range::positive());
  st.settle_min = c.number("settle_min", 0.05, Range::non_negative());
  st.settle_max = c.number("settle_max", 1.0, Range::positive());
  if (st.settle_max < st.settle_min) c.error("settle_max", "must not be below settle_min");
  st.max_velocity = c.number("max_velocity", 0.2, Range::positive());
  st.servo_alpha = c.number("servo_alpha", 0.5, Range::left_open(0.0, 1.0));
  st.loose_fraction = c.number("loose_fraction", 0.3, Range::open(0.0, 0.6));
  st.lifts = static_cast<int>(c.integer("lifts", Range::closed(1, 100)).value_or(1));
  st.n_ini = static_cast<int>(c.integer("n_ini", Range::closed(0, 100000)).value_or(std::min(8, st.gyrations)));
  st.n_des = static_cast<int>(c.integer("n_des", Range::closed(0, 100000)).value_or(std::min(100, st.gyrations)));
  st.n_max = static_cast<int>(c.integer("n_max", Range::closed(0, 100000)).value_or(st.gyrations));
  for (const char* k : {"n_ini", "n_des", "n_max"}) {
    const int v = std::string(k) == "n_ini" ? st.n_ini : std::string(k) == "n_des" ? st.n_des : st.n_max;
    if (v > st.gyrations) c.error(k, fmt::format("{} is more than the {} gyrations of the run", v, st.gyrations));
  }
  st.layers = static_cast<int>(c.integer("layers", Range::closed(1, 10000)).value_or(44));
  auto gyration_list = [&](const char* key, std::vector<int> fallback) {
    auto v = c.numbers(key, Range::closed(-1.0, 100000.0));  // -1: the settled specimen, before loading
    if (!v) return fallback;
    std::vector<int> out;
    for (double x : *v) {
      if (x != std::floor(x)) {
        c.error(key, fmt::format("{} is not a gyration number (a whole number)", x));
        return fallback;
      }
      if (x <= st.gyrations) out.push_back(static_cast<int>(x));  // later ones never come (a shortened run)
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  std::vector<int> marks = {0, st.n_ini, st.n_des, st.n_max};
  std::sort(marks.begin(), marks.end());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
  st.layers_at = gyration_list("layers_at", marks);
  st.vtk_at = gyration_list("vtk_at", {0, st.gyrations});
  st.track_near = static_cast<int>(c.integer("track_near", Range::closed(0, 1000)).value_or(0));
  c.finish();

  // The mix.
  g.aggregate_material = material_ref(m, "material", world);
  g.fines_material = m.has("fines_material") ? material_ref(m, "fines_material", world) : g.aggregate_material;
  read_gradation(m, mix);
  auto mass = m.number("mass", Range::positive());
  auto height = m.number("height", Range::positive());
  const double design = m.number("design_gmm_percent", 96.0, Range::left_open(0.0, 100.0));
  if (mass && height) m.error("height", "give the specimen's mass (kg) or its height (m), not both");
  if (!mass && !height && !m.has("mass") && !m.has("height"))
    m.error("mass", "missing; give the specimen's mass (kg) or its height (m) at design_gmm_percent");
  const double R = st.radius;
  if (mass) mix.mass = *mass;
  if (height) mix.mass = design / 100.0 * mix.gmm * MixDesign::kWaterDensity * kPi * R * R * *height;
  auto fines = m.choice("fines", {"omit", "mastic", "spheres"});
  mix.fines = !fines || *fines == "mastic" ? FinesMode::Mastic
              : *fines == "omit"           ? FinesMode::Omit
                                           : FinesMode::Spheres;
  // %Gmm by mass and height, or by Chen, Huang and Shu's estimate from the coarse skeleton (the default with fines
  // omitted; with mastic balls or fine spheres it takes them as the part of the fines and binder that is simulated).
  const auto method = m.choice("volumetric_method", {"mass_height", "coarse_estimate"});
  g.coarse_estimate = method ? *method == "coarse_estimate" : mix.fines == FinesMode::Omit;
  mix.mastic_diameter = m.number("mastic_diameter", 2e-3, Range::positive());
  if (m.has("mastic_volume_percent"))
    mix.mastic_volume_fraction = m.number("mastic_volume_percent", 10.0, Range{0.0, 100.0, false, true}) / 100.0;
  mix.fines_min = m.number("fines_min_mm", 1.18, Range::positive()) * 1e-3;
  if (mix.fines == FinesMode::Spheres && mix.fines_min >= mix.cutoff)
    m.error("fines_min_mm",
            fmt::format("{:g} mm is not below the fines cut-off {:g} mm", mix.fines_min * 1e3, mix.cutoff * 1e3));
  m.finish();

  // Sensors.
  auto ss = top.subs("sensor");
  for (std::size_t k = 0; k < ss.size(); ++k) {
    Section& s = ss[k];
    SensorSpec sp;
    sp.name = s.string("name").value_or(fmt::format("sensor{}", k));
    sp.diameter = s.required_number("diameter", Range::positive());
    sp.material = material_ref(s, "material", world);
    auto depth = s.number("depth", Range::closed(0.0, 1.0));
    auto pos = s.vec3("position");
    if (depth && pos) s.error("position", "give depth (a fraction of the height, on the axis) or position, not both");
    sp.depth = depth.value_or(0.5);
    if (s.has("offset")) {
      auto off = s.numbers("offset", Range::any());
      if (off && off->size() != 2)
        s.error("offset", "expected [dx, dy], the horizontal offset from the axis in m");
      else if (off)
        sp.offset = Vec3((*off)[0], (*off)[1], 0.0);
      if (pos) s.error("offset", "an offset goes with depth, not with position");
    }
    sp.has_position = pos.has_value();
    if (pos) sp.position = *pos;
    sp.rate = s.number("rate", 100.0, Range::positive());
    sp.face_area = s.number("face_area", 0.0, Range::positive());
    if (std::isfinite(sp.diameter) && std::isfinite(R)) {
      if (sp.diameter >= 2.0 * R)
        s.error("diameter", fmt::format("{:g} m is not smaller than the mould's diameter {:g} m: the sensor is larger "
                                        "than the mould",
                                        sp.diameter, 2.0 * R));
      else if (std::hypot(sp.offset.x(), sp.offset.y()) + 0.5 * sp.diameter > R)
        s.error("offset", fmt::format("a sensor of diameter {:g} m {:g} m off the axis is outside the mould (radius "
                                      "{:g} m)",
                                      sp.diameter, std::hypot(sp.offset.x(), sp.offset.y()), R));
      else if (pos) {
        const double r = 0.5 * sp.diameter, rho = std::hypot(pos->x(), pos->y());
        if (rho + r > R || pos->z() - r < 0.0 || pos->z() + r > std::max(st.mould_height, 0.0))
          s.error("position", fmt::format("a sensor of diameter {:g} m at [{:g}, {:g}, {:g}] is outside the mould "
                                          "(radius {:g} m, from z = 0 on the bottom plate up to its height {:g} m)",
                                          sp.diameter, pos->x(), pos->y(), pos->z(), R, st.mould_height));
      }
    }
    s.finish();
    g.sensors.specs.push_back(sp);
  }
  if (diag.errors().size() > errors_before) return false;

  // Whole-mix checks: the specimen must fit the mould, and the spheres must be a number the engine can handle.
  const double mould = kPi * R * R * st.mould_height;
  if (mix.voidless_volume() > mould)
    m.error(mass ? "mass" : "height",
            fmt::format("a specimen of {:.4g} kg has a voidless volume of {:.4g} cm3 (Gmm {:.4g}), more than the mould "
                        "holds ({:.4g} cm3: diameter {:g} m, height {:g} m): it cannot fit",
                        mix.mass, mix.voidless_volume() * 1e6, mix.gmm, mould * 1e6, 2.0 * R, st.mould_height));
  const double count = expected_sphere_count(mix);
  if (count > 3e6)
    m.error("fines", fmt::format("the mix makes about {:.3g} spheres (more than 3 million): omit the fines, lump them "
                                 "into mastic balls, or raise fines_min_mm / fines_cutoff_mm",
                                 count));
  if (mix.coarse_mass() <= 0.0 && mix.fines != FinesMode::Spheres)
    m.error("fines_cutoff_mm", "no aggregate is coarser than the cut-off: nothing would be simulated as stones");
  return diag.errors().size() == errors_before;
}

}  // namespace

std::unique_ptr<Scenario> read_gyratory(Section& top, SceneContext& ctx) {
  auto g = std::make_unique<GyratoryCompactor>();
  if (!read_tables(top, ctx.world, *g)) return nullptr;
  return g;
}

}  // namespace pavedem
