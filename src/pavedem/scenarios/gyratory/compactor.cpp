#include "pavedem/scenarios/gyratory/compactor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pavedem/scenario/fill.hpp"
#include "pavedem/scenarios/gyratory/recorder.hpp"

namespace pavedem {

namespace {
constexpr double kNotYet = MotionComponent::kNotYet;
constexpr std::uint32_t kStateTag = 0x47595241;  // "GYRA"

MotionComponent servo(const Vec3& direction, double force, const GyratorySettings& s) {
  MotionComponent m;
  m.kind = MotionComponent::Kind::Servo;
  m.start = kNotYet;
  m.direction = direction;
  m.target_force = force;
  m.max_velocity = s.max_velocity;
  m.alpha = s.servo_alpha;
  return m;
}

/// Volume of the part of a sphere (centre height zc, radius r) between heights z1 < z2.
double slab_volume(double zc, double r, double z1, double z2) {
  const double u1 = std::clamp(z1 - zc, -r, r), u2 = std::clamp(z2 - zc, -r, r);
  if (u2 <= u1) return 0.0;
  return kPi * (r * r * (u2 - u1) - (u2 * u2 * u2 - u1 * u1 * u1) / 3.0);
}
}  // namespace

void GyratoryCompactor::build(World& world, std::uint64_t seed) {
  // Density scaling slows the particles' own motion by sqrt(scaling) (World::settings): the phases timed by that
  // motion (falling to rest, taking up the load) last as much longer, so that they take the same steps as without
  // it. The gyration keeps its frequency: it is the machine's.
  const double slow = std::sqrt(world.settings.density_scaling);
  settings.settle_min *= slow;
  settings.settle_max *= slow;
  settings.pressure_ramp *= slow;
  settings.load_max *= slow;
  const GyratorySettings& s = settings;
  const double R = s.radius;
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 0x6779726174ull);
  const SpecimenSpheres spheres = draw_specimen(mix, rng);
  groups = spheres.groups;
  group_coarse = spheres.group_coarse;
  if (!sensors.empty()) {
    groups.push_back("sensor");
    group_coarse.push_back(true);  // a sensor stands in for a coarse stone
  }
  const int sensor_group = static_cast<int>(groups.size()) - 1;
  group_count.assign(groups.size(), 0);

  double sensor_volume = 0.0;
  for (const SensorSpec& k : sensors.specs) sensor_volume += kPi / 6.0 * k.diameter * k.diameter * k.diameter;
  coarse_volume = spheres.coarse_volume + sensor_volume;
  solid_volume = spheres.total_volume + sensor_volume;
  loose_height = solid_volume / (kPi * R * R * s.loose_fraction);
  double dmax = 0.0, dmin = std::numeric_limits<double>::infinity();
  for (double d : spheres.diameter) dmax = std::max(dmax, d), dmin = std::min(dmin, d);
  for (const SensorSpec& k : sensors.specs) dmax = std::max(dmax, k.diameter), dmin = std::min(dmin, k.diameter);
  loose_height = std::max(loose_height, dmax);

  Particles& P = world.particles;
  const std::size_t first = P.size();
  group_of_id.assign(first, -1);
  // Sensors first: placed where asked, the mix is placed around them.
  sensors.ids.clear();
  sensors.speed_up = s.speed_up;
  for (const SensorSpec& k : sensors.specs) {
    const double r = 0.5 * k.diameter;
    Vec3 x = k.position;
    if (!k.has_position) x = k.offset + Vec3(0.0, 0.0, std::clamp((1.0 - k.depth) * loose_height, r, loose_height - r));
    for (std::size_t p = first; p < P.size(); ++p)
      if ((P.x[p] - x).norm() < P.radius[p] + r)
        throw InputError(
            fmt::format("sensor \"{}\" at [{:.4g}, {:.4g}, {:.4g}] m overlaps another sensor: place them "
                        "farther apart",
                        k.name, x.x(), x.y(), x.z()));
    sensors.ids.push_back(static_cast<std::int64_t>(P.size()));
    world.add_sphere(x, r, k.material);
    group_of_id.push_back(sensor_group);
    ++group_count[sensor_group];
  }
  // The mix, lift by lift: each lift gets every L-th sphere (largest first), so each holds an equal share of every
  // size class, and is placed in its own slice of the loose column. All lifts settle together.
  const int L = std::max(1, s.lifts);
  for (int lift = 0; lift < L; ++lift) {
    std::vector<double> radii;
    std::vector<int> group;
    for (std::size_t i = static_cast<std::size_t>(lift); i < spheres.diameter.size();
         i += static_cast<std::size_t>(L)) {
      radii.push_back(0.5 * spheres.diameter[i]);
      group.push_back(spheres.group[i]);
    }
    FillRegion region;
    region.kind = FillRegion::Kind::Cylinder;
    region.radius = R;
    const double z0 = loose_height * lift / L, z1 = loose_height * (lift + 1) / L;
    region.point = Vec3(0.0, 0.0, z0);
    region.height = z1 - z0;
    // The largest stone must fit the slice: a lift thinner than it is widened into its neighbours.
    if (region.height < dmax) {
      region.point.z() = std::max(0.0, std::min(z0, loose_height - dmax));
      region.height = dmax;
    }
    const std::vector<Vec3> pos = random_fill(region, radii, P.x, P.radius, rng, 20000);
    if (pos.size() < radii.size()) {
      const std::string widened =
          region.height > z1 - z0
              ? fmt::format(
                    ", or use fewer gyratory.lifts (each lift's slice, {:.4g} m, is widened to the largest "
                    "particle's {:.4g} m, sensors included, into the lifts next to it)",
                    z1 - z0, dmax)
              : "";
      throw InputError(fmt::format(
          "could place only {} of the {} spheres of lift {} in the loose column ({:.4g} m tall at a solid fraction of "
          "{:.2f}): lower gyratory.loose_fraction{}",
          pos.size(), radii.size(), lift, loose_height, s.loose_fraction, widened));
    }
    for (std::size_t k = 0; k < pos.size(); ++k) {
      const int mat = groups.size() > 0 && !spheres.group_coarse[group[k]] ? fines_material : aggregate_material;
      world.add_sphere(pos[k], radii[k], mat);
      group_of_id.push_back(group[k]);
      ++group_count[group[k]];
    }
  }

  specimen_mass = 0.0;
  for (std::size_t p = first; p < P.size(); ++p) specimen_mass += world.true_mass(p);

  // The machine: bottom plate (plane, normal up), the mould (inner cylinder), the top plate (plane, normal down).
  const double area = kPi * R * R;
  const double below = 0.25 * R;  // the mould reaches below the bottom plate, so its tilted lower end stays under it
  const double top0 = loose_height + 0.5 * dmin;
  Wall bottom;
  bottom.name = "bottom";
  bottom.shape = WallShape::Plane;
  bottom.material = s.material;
  bottom.point0 = bottom.point = Vec3::Zero();
  bottom.axis0 = bottom.axis = Vec3::UnitZ();
  bottom.area = area;
  wall_bottom = world.walls.size();
  wall_mould = wall_bottom + 1;
  wall_top = wall_bottom + 2;
  if (!s.ram_top) {
    bottom_servo_ = {wall_bottom, bottom.motion.components.size()};
    bottom.motion.components.push_back(servo(Vec3::UnitZ(), s.pressure * area, s));
  }
  Wall mould;
  mould.name = "mould";
  mould.shape = WallShape::Cylinder;
  mould.material = s.material;
  mould.point0 = mould.point = Vec3(0.0, 0.0, -below);
  mould.axis0 = mould.axis = Vec3::UnitZ();
  mould.radius = R;
  mould.height = std::max(s.mould_height, top0 + dmax) + below;
  mould.area = area;
  MotionComponent gyr;
  gyr.kind = MotionComponent::Kind::Gyration;
  gyr.start = kNotYet;
  gyr.axis = Vec3::UnitZ();
  gyr.angle = s.angle;
  gyr.angular_velocity = 2.0 * kPi * s.frequency();
  gyr.ramp = s.angle_ramp / s.frequency();
  gyration_ = {wall_mould, mould.motion.components.size()};
  mould.motion.components.push_back(gyr);
  Wall top;
  top.name = "top";
  top.shape = WallShape::Plane;
  top.material = s.material;
  top.point0 = top.point = Vec3(0.0, 0.0, top0);
  top.axis0 = top.axis = -Vec3::UnitZ();
  top.area = area;
  top_servo_ = {wall_top, top.motion.components.size()};
  top.motion.components.push_back(servo(-Vec3::UnitZ(), s.pressure * area, s));
  top.motion.components.back().ramp = s.pressure_ramp;
  if (s.plates_follow) {
    // Both plates fit inside the mould: each is carried sideways with the mould's axis at its height (and the
    // servo's advance, which comes first), so the specimen is sheared between them as a whole.
    MotionComponent follow = gyr;
    follow.kind = MotionComponent::Kind::Follow;
    bottom.motion.components.push_back(follow);
    top.motion.components.push_back(follow);
  }
  world.walls.push_back(std::move(bottom));
  world.walls.push_back(std::move(mould));
  world.walls.push_back(std::move(top));

  // Tracked particles: the nearest to each sensor now, in the loose placement (ties broken by id).
  sensors.choose_tracked(world, first, s.track_near);
  sensors.reset();
}

double GyratoryCompactor::inertial_number(const World& w) const {
  const Particles& P = w.particles;
  double volume = 0.0, dv = 0.0, mass = 0.0;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const auto id = static_cast<std::size_t>(P.id[p]);
    if (id >= group_of_id.size() || group_of_id[id] < 0) continue;
    const double r = P.radius[p], v = 4.0 / 3.0 * kPi * r * r * r;
    volume += v;
    dv += 2.0 * r * v;
    mass += P.mass[p];
  }
  if (!(volume > 0.0)) return 0.0;
  const double rate = 2.0 * kPi * settings.frequency() * settings.angle;
  return rate * (dv / volume) * std::sqrt(mass / volume / settings.pressure);
}

double GyratoryCompactor::max_duration() const {
  return settings.settle_max + settings.pressure_ramp + settings.load_max +
         (settings.gyrations + 0.5) / settings.frequency();
}

const char* GyratoryCompactor::phase_name() const {
  switch (state.phase) {
    case Phase::Settling:
      return "settling";
    case Phase::Loading:
      return "loading";
    case Phase::Gyrating:
      return "gyrating";
    case Phase::Done:
      return "done";
  }
  return "?";
}

void GyratoryCompactor::start_loading(World& world) {
  const Particles& P = world.particles;
  const double ztop = world.walls[wall_bottom].point.z() + particle_height(world);
  const double rmin = P.radius.empty() ? 0.0 : *std::min_element(P.radius.begin(), P.radius.end());
  Wall& top = world.walls[wall_top];
  MotionComponent& m = top_servo_.in(world.walls);
  // Down to just above the highest particle: the plate touches nothing on the way, so nothing is disturbed.
  const double target = ztop + 0.05 * rmin;
  const double drop = top.point.z() - target;
  if (drop > 0.0) m.servo_offset += drop;  // direction is -z
  m.start = world.time();
  state.t_loading = world.time();
  state.phase = Phase::Loading;
  sensors.start_recording(world);
}

void GyratoryCompactor::start_gyrating(World& world) {
  const double t = world.time();
  const Wall& bottom = world.walls[wall_bottom];
  const Wall& top = world.walls[wall_top];
  MotionComponent& g = gyration_.in(world.walls);
  double z = top.point.z();
  if (settings.pivot == GyratorySettings::Pivot::Bottom) z = bottom.point.z();
  if (settings.pivot == GyratorySettings::Pivot::Height) z = bottom.point.z() + settings.pivot_height;
  g.pivot = Vec3(0.0, 0.0, z);
  g.start = t;
  for (std::size_t w : {wall_bottom, wall_top})
    for (MotionComponent& f : world.walls[w].motion.components)
      if (f.kind == MotionComponent::Kind::Follow) {
        f.pivot = g.pivot;  // the plates follow the axis through the mould's pivot, from the same moment
        f.start = t;
      }
  if (!settings.ram_top) {
    top_servo_.in(world.walls).end = t;  // locked where it stands
    bottom_servo_.in(world.walls).start = t;
  }
  state.t_gyration = t;
  state.phase = Phase::Gyrating;
  if (clock_) state.wall_at_first = clock_->elapsed();
}

void GyratoryCompactor::after_step(World& world) {
  event_ = Event{};
  const bool settling = state.phase == Phase::Settling;
  const int n = advance(world);
  event_.settled = settling && state.phase != Phase::Settling;
  event_.gyration = n;
  if (n >= 0) {
    // The specimen at gyration n: what gyrations.csv and the summary report.
    state.height.push_back(height(world));
    state.gmm.push_back(volumetrics(world).gmm_percent);
  }
}

int GyratoryCompactor::advance(World& world) {
  const double t = world.time(), dt = world.dt();
  switch (state.phase) {
    case Phase::Settling: {
      if (t < settings.settle_min - 0.5 * dt || (world.steps() & 63) != 0) {
        if (t < settings.settle_max - 0.5 * dt) return -1;
      }
      bool rest = false;
      if (t >= settings.settle_min - 0.5 * dt) {
        const Energy e = world.energy();
        double m = 0.0;
        for (std::size_t p = 0; p < world.particles.size(); ++p) m += world.true_mass(p);  // invariant to scaling
        rest = (e.kinetic + e.rotational) / m < settings.settle_ke;
      }
      if (rest || t >= settings.settle_max - 0.5 * dt) {
        state.settled_by_criterion = rest;
        start_loading(world);
      }
      return -1;
    }
    case Phase::Loading:
      if (t >= state.t_loading + settings.pressure_ramp - 0.5 * dt &&
          (ram_force_top(world) >= 0.95 * settings.pressure * kPi * settings.radius * settings.radius ||
           t >= state.t_loading + settings.pressure_ramp + settings.load_max - 0.5 * dt)) {
        start_gyrating(world);
        state.gyration = 0;
        return 0;
      }
      return -1;
    case Phase::Gyrating: {
      const auto n = static_cast<std::int32_t>(std::floor((t - state.t_gyration) * settings.frequency() + 1e-9));
      if (n <= state.gyration) return -1;
      state.gyration = n;
      if (n >= settings.gyrations) state.phase = Phase::Done;
      return n;
    }
    case Phase::Done:
      return -1;
  }
  return -1;
}

double GyratoryCompactor::height(const World& w) const {
  return w.walls[wall_top].point.z() - w.walls[wall_bottom].point.z();
}

double GyratoryCompactor::ram_force_top(const World& w) const { return w.walls[wall_top].force.z(); }

double GyratoryCompactor::ram_force(const World& w) const {
  return settings.ram_top ? w.walls[wall_top].force.z() : -w.walls[wall_bottom].force.z();
}

Volumetrics GyratoryCompactor::volumetrics(const World& w) const {
  const double h = height(w), R = settings.radius;
  if (coarse_estimate) return volumetrics_coarse_estimate(mix, coarse_volume / (kPi * R * R * h));
  return volumetrics_mass_height(specimen_mass, mix.gmm, R, h);
}

double GyratoryCompactor::particle_height(const World& w) const {
  const Particles& P = w.particles;
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < P.size(); ++p) top = std::max(top, P.x[p].z() + P.radius[p]);
  return top - w.walls[wall_bottom].point.z();
}

std::vector<double> GyratoryCompactor::layer_packing(const World& w, int n, std::vector<double>& z_mid,
                                                     double height_given) const {
  const double zb = w.walls[wall_bottom].point.z(), h = height_given > 0.0 ? height_given : height(w);
  const double dz = h / n;
  std::vector<double> vol(static_cast<std::size_t>(n), 0.0);
  const Particles& P = w.particles;
  // Particles in id order, so that the sums do not depend on how they are stored.
  for (std::size_t id = 0; id < P.size(); ++id) {
    const std::size_t p = w.index_of_id(static_cast<std::int64_t>(id));
    const double zc = P.x[p].z() - zb, r = P.radius[p];
    const int lo = std::max(0, static_cast<int>(std::floor((zc - r) / dz)));
    const int hi = std::min(n - 1, static_cast<int>(std::floor((zc + r) / dz)));
    for (int k = lo; k <= hi; ++k) vol[k] += slab_volume(zc, r, k * dz, (k + 1) * dz);
  }
  const double slab = kPi * settings.radius * settings.radius * dz;
  z_mid.resize(vol.size());
  for (int k = 0; k < n; ++k) {
    vol[k] /= slab;
    z_mid[k] = (k + 0.5) * dz;
  }
  return vol;
}

void GyratoryCompactor::save(BinaryWriter& out) const {
  out.put(kStateTag);
  out.put(static_cast<std::int32_t>(state.phase));
  out.put(state.t_loading);
  out.put(state.t_gyration);
  out.put(state.gyration);
  out.put<std::uint8_t>(state.settled_by_criterion ? 1 : 0);
  out.put(state.wall_at_first);
  out.put_vector(state.height);
  out.put_vector(state.gmm);
  sensors.save(out);
}

void GyratoryCompactor::restore(BinaryReader& in) {
  if (in.get<std::uint32_t>() != kStateTag) throw InputError("the checkpoint holds no gyratory compactor state");
  const auto phase = in.get<std::int32_t>();
  if (phase < 0 || phase > 3) throw InputError("the checkpoint's gyratory phase is corrupt");
  state.phase = static_cast<Phase>(phase);
  in.get(state.t_loading);
  in.get(state.t_gyration);
  in.get(state.gyration);
  state.settled_by_criterion = in.get<std::uint8_t>() != 0;
  in.get(state.wall_at_first);
  in.get_vector(state.height);
  in.get_vector(state.gmm);
  sensors.restore(in);
}

}  // namespace pavedem
