// Reading [paver] and [mix] (docs/config.md, "Paver").
#include <fmt/format.h>

#include <cmath>

#include "pavedem/scenarios/paver/paver.hpp"

namespace pavedem {

using config::Range;
using config::Section;

std::unique_ptr<Scenario> read_paver(Section& top, SceneContext& ctx) {
  config::Diagnostics& diag = top.diagnostics();
  const std::size_t errors_before = diag.errors().size();
  auto psec = top.sub("paver");
  auto msec = top.sub("mix");
  if (!psec) return nullptr;
  if (!msec) {
    if (!top.has("mix")) diag.error(top.line_of("paver"), "mix", "[paver] needs a [mix] table: the gradation it lays");
    return nullptr;
  }
  Section& c = *psec;
  Section& m = *msec;
  World& world = ctx.world;
  auto p = std::make_unique<Paver>();
  PaverSettings& s = p->settings;
  s.tool_material = material_ref(c, "tool_material", world);
  s.base_material = c.has("base_material") ? material_ref(c, "base_material", world) : s.tool_material;
  s.speed = c.number("speed", 5.0, Range::left_open(0.0, 60.0)) / 60.0;
  s.width = c.number("width", 0.2, Range::positive());
  s.thickness = c.number("thickness", 0.05, Range::positive());
  s.angle = c.number("angle_deg", 1.0, Range::closed(0.0, 10.0)) * kPi / 180.0;
  s.length = c.number("length", 0.3, Range::positive());
  s.fill_time = c.number("fill_time", 0.15, Range::positive());
  s.settle_time = c.number("settle_time", 0.1, Range::non_negative());
  s.screed_length = c.number("screed_length", 0.12, Range::positive());
  s.screed_depth = c.number("screed_depth", 0.02, Range::positive());
  s.screed_amplitude = c.number("screed_amplitude", 0.01, Range::non_negative());
  s.screed_frequency = c.number("screed_frequency", 20.0, Range::non_negative());
  s.tamper_length = c.number("tamper_length", 0.02, Range::positive());
  s.tamper_depth = c.number("tamper_depth", 0.06, Range::positive());
  s.tamper_amplitude = c.number("tamper_amplitude", 0.008, Range::non_negative());
  s.tamper_frequency = c.number("tamper_frequency", 30.0, Range::non_negative());
  s.tamper_height = c.number("tamper_height", 1.1 * s.thickness, Range::positive());
  s.gap = c.number("gap", 0.003, Range::non_negative());
  s.auger_radius = c.number("auger_radius", 0.03, Range::positive());
  s.auger_shaft = c.number("auger_shaft", 0.008, Range::positive());
  s.auger_pitch = c.number("auger_pitch", 0.05, Range::positive());
  s.auger_rpm = c.number("auger_rpm", 60.0, Range::non_negative());
  s.auger_gap = c.number("auger_gap", 0.02, Range::non_negative());
  s.auger_height = c.number("auger_height", s.thickness + s.auger_radius, Range::positive());
  s.head_height = c.number("head_height", s.auger_height, Range::positive());
  if (s.auger_height <= s.auger_radius)
    c.error("auger_height", fmt::format("the auger's axis {:g} m above the base with flights of radius {:g} m would "
                                        "strike the base",
                                        s.auger_height, s.auger_radius));
  s.factory_length = c.number("factory_length", 0.1, Range::positive());
  s.factory_height = c.number("factory_height", 0.06, Range::positive());
  s.factory_bottom = c.number("factory_bottom", 1.5 * s.thickness, Range::non_negative());
  s.factory_velocity = c.vec3("factory_velocity").value_or(Vec3(0.0, 0.0, -0.5));
  s.loose_density = c.number("loose_density", 0.0, Range::positive());  // 0: from the aggregate, below
  s.record_every = c.number("record_every", 0.005, Range::positive());
  s.sample_length = c.number("sample_length", 0.05, Range::positive());
  s.moving_speed = c.number("moving_speed", 0.01, Range::positive());
  s.track = static_cast<int>(c.integer("track", Range::closed(0, 100000)).value_or(10));
  if (s.auger_shaft >= s.auger_radius)
    c.error("auger_shaft",
            fmt::format("{:g} m is not below the flight's radius {:g} m", s.auger_shaft, s.auger_radius));
  if (s.thickness - s.screed_amplitude <= 0.0)
    c.error("screed_amplitude", fmt::format("the screed's trailing edge, {:g} m above the base, vibrating by {:g} m, "
                                            "would strike the base: the screed must stay above it",
                                            s.thickness, s.screed_amplitude));
  if (s.tamper_height - s.tamper_amplitude <= 0.0)
    c.error("tamper_amplitude", fmt::format("the tamper's bottom, {:g} m above the base, vibrating by {:g} m, would "
                                            "strike the base",
                                            s.tamper_height, s.tamper_amplitude));

  p->settings.aggregate_material = material_ref(m, "material", world);
  MixDesign& mix = p->mix;
  read_gradation(m, mix);
  if (auto fines = m.string("fines"); fines && *fines != "omit")
    m.error("fines", fmt::format("\"{}\": the paver lays the aggregate coarser than fines_cutoff_mm only; give "
                                 "fines = \"omit\" or leave it out",
                                 *fines));
  m.finish();
  c.finish();
  if (diag.errors().size() > errors_before) return nullptr;

  const double rho = world.materials[static_cast<std::size_t>(s.aggregate_material)].density;
  if (!(s.loose_density > 0.0)) s.loose_density = 0.55 * rho;
  double dmax = 0.0, coarse = 0.0;
  for (const SizeClass& sc : mix.classes)
    if (!sc.fine && sc.mass_fraction > 0.0) dmax = std::max(dmax, sc.d_max), coarse += sc.mass_fraction;
  if (coarse <= 0.0) {
    m.error("fines_cutoff_mm", "no aggregate is coarser than the cut-off: the factory would insert nothing");
    return nullptr;
  }
  for (const auto& [key, size] : {std::pair<const char*, double>{"width", s.width},
                                  {"factory_height", s.factory_height},
                                  {"factory_length", s.factory_length}})
    if (size < dmax)
      c.error(key,
              fmt::format("{:g} m is smaller than the largest sphere of the gradation ({:g} mm)", size, dmax * 1e3));
  // The region must hold what arrives while a sphere falls through it (at a loose solid fraction of 0.3).
  const double vz = std::max(-s.factory_velocity.z(), 0.0);
  const double fall = vz > 0.0 ? s.factory_height / vz : std::sqrt(2.0 * s.factory_height / 9.81);
  const double holds = 0.3 * rho * s.factory_length * s.width * s.factory_height;
  if (s.mass_rate() * fall > holds)
    c.error("factory_height",
            fmt::format("the factory's region ({:g} x {:g} x {:g} m) holds {:.3g} kg at a loose solid fraction of 0.3, "
                        "but the paving rate ({:.3g} kg/s) brings {:.3g} kg in the {:.3g} s a sphere takes to fall "
                        "through it: enlarge the region (factory_length, factory_height) or speed the spheres "
                        "(factory_velocity)",
                        s.factory_length, s.width, s.factory_height, holds, s.mass_rate(), s.mass_rate() * fall, fall));
  if (diag.errors().size() > errors_before) return nullptr;
  return p;
}

}  // namespace pavedem
