#include "pavedem/scenarios/paver/paver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>

#include "pavedem/analysis/compaction.hpp"
#include "pavedem/core/files.hpp"
#include "pavedem/geometry/shapes.hpp"
#include "pavedem/output/output.hpp"

namespace pavedem {

namespace {

constexpr std::uint32_t kStateTag = 0x50415652;  // "PAVR"
constexpr std::uint32_t kFilesTag = 0x50415646;  // "PAVF"

Wall plane_wall(const char* name, const Vec3& point, const Vec3& normal, int material) {
  Wall w;
  w.name = name;
  w.shape = WallShape::Plane;
  w.point0 = w.point = point;
  w.axis0 = w.axis = normal;
  w.material = material;
  return w;
}

Wall mesh_wall(const char* name, TriangleMesh mesh, const Vec3& point, int material) {
  Wall w;
  w.name = name;
  w.shape = WallShape::Mesh;
  w.mesh = std::make_shared<const MeshWallShape>(std::move(mesh), std::string("built-in ") + name);
  w.point0 = w.point = point;
  w.axis0 = w.axis = Vec3::UnitZ();
  w.material = material;
  return w;
}

MotionComponent travel(double speed) {
  MotionComponent m;
  m.kind = MotionComponent::Kind::Velocity;
  m.velocity = Vec3(speed, 0.0, 0.0);
  m.start = MotionComponent::kNotYet;  // from the start of paving
  return m;
}

MotionComponent vibration(double amplitude, double frequency) {
  MotionComponent m;
  m.kind = MotionComponent::Kind::Vibration;
  m.amplitude = amplitude;
  m.frequency = frequency;
  m.direction = Vec3::UnitZ();
  m.start = MotionComponent::kNotYet;
  return m;
}

}  // namespace

void Paver::build(World& world, std::uint64_t seed) {
  PaverSettings& s = settings;
  world.settings.growing = true;
  const double W = s.width, t = s.thickness;
  // The screed: a plate over the width, its bottom's trailing edge at (0, t), turned by the paving angle about the
  // y axis so that its leading edge is higher.
  const double c = std::cos(s.angle), sn = std::sin(s.angle);
  TriangleMesh screed = box_mesh(s.screed_length, W, s.screed_depth);
  const double x_corner = -0.5 * s.screed_length * c + 0.5 * s.screed_depth * sn;  // trailing bottom corner, turned
  const double z_corner = -0.5 * s.screed_length * sn - 0.5 * s.screed_depth * c;
  screed.transform(1.0, Vec3(0.0, -s.angle * 180.0 / kPi, 0.0), Vec3(-x_corner, 0.0, t - z_corner));
  const Vec3 screed_point(0.0, 0.0, t);  // the trailing edge: its height is the screed's
  // The tamper in front of it, its bottom at tamper_height.
  const double x_tamper = s.screed_length * c + s.gap;
  TriangleMesh tamper = box_mesh(s.tamper_length, W, s.tamper_depth);
  tamper.transform(1.0, Vec3::Zero(),
                   Vec3(x_tamper + 0.5 * s.tamper_length, 0.0, s.tamper_height + 0.5 * s.tamper_depth));
  // The auger across the lane in front of the tamper, its axis at the tamper's bottom or higher.
  const double x_auger = x_tamper + s.tamper_length + s.auger_gap + s.auger_radius;
  const double z_auger = s.auger_height;
  // Short of the fences by the largest sphere at each end, so that what it conveys can pass round its ends.
  double dmax = 0.0;
  for (const SizeClass& sc : mix.classes)
    if (!sc.fine && sc.mass_fraction > 0.0) dmax = std::max(dmax, sc.d_max);
  const double auger_length = std::max(W - 2.0 * dmax, 0.5 * W);
  TriangleMesh auger = auger_mesh(s.auger_shaft, s.auger_radius, s.auger_pitch, auger_length);
  auger.transform(1.0, Vec3(0.0, 0.0, 90.0), Vec3(x_auger, -0.5 * auger_length, z_auger));  // along +y
  const double x_front = x_auger + s.auger_radius + s.factory_length;

  wall_base = world.walls.size();
  world.walls.push_back(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), s.base_material));
  world.walls.push_back(plane_wall("fence_left", Vec3(0.0, -0.5 * W, 0.0), Vec3::UnitY(), s.tool_material));
  world.walls.push_back(plane_wall("fence_right", Vec3(0.0, 0.5 * W, 0.0), -Vec3::UnitY(), s.tool_material));
  world.walls.push_back(plane_wall("start_block", Vec3::Zero(), Vec3::UnitX(), s.tool_material));
  Wall hopper = plane_wall("hopper_front", Vec3(x_front, 0.0, 0.0), -Vec3::UnitX(), s.tool_material);
  hopper.motion.components.push_back(travel(s.speed));
  const std::size_t wall_hopper = world.walls.size();
  world.walls.push_back(hopper);
  wall_screed = world.walls.size();
  world.walls.push_back(mesh_wall("screed", std::move(screed), screed_point, s.tool_material));
  wall_tamper = world.walls.size();
  world.walls.push_back(mesh_wall("tamper", std::move(tamper), Vec3(x_tamper, 0.0, s.tamper_height), s.tool_material));
  wall_auger = world.walls.size();
  Wall aw = mesh_wall("auger", std::move(auger), Vec3(x_auger, 0.0, z_auger), s.tool_material);
  MotionComponent spin;
  spin.kind = MotionComponent::Kind::Rotation;
  spin.axis = Vec3::UnitY();
  spin.pivot = aw.point0;
  spin.angular_velocity = -s.auger_rpm * 2.0 * kPi / 60.0;
  aw.motion.components.push_back(spin);
  world.walls.push_back(aw);
  // Each tool: its vibration (screed, tamper), then its travel; the auger turns about its axis, then travels.
  world.walls[wall_screed].motion.components.push_back(vibration(s.screed_amplitude, s.screed_frequency));
  world.walls[wall_tamper].motion.components.push_back(vibration(s.tamper_amplitude, s.tamper_frequency));
  vibration_[0] = {wall_screed, 0};
  vibration_[1] = {wall_tamper, 0};
  for (int k = 0; k < kTools; ++k) {
    Wall& w = world.walls[tool_wall(k)];
    travel_[k] = {tool_wall(k), w.motion.components.size()};
    w.motion.components.push_back(travel(s.speed));
  }
  travel_hopper_ = {wall_hopper, 0};

  // The factory: the coarse classes, in the region between the auger and the hopper's front.
  FactorySettings f;
  double coarse = 0.0;
  for (const SizeClass& sc : mix.classes)
    if (!sc.fine) coarse += sc.mass_fraction;
  for (SizeClass sc : mix.classes)
    if (!sc.fine) {
      sc.mass_fraction /= coarse;
      f.classes.push_back(sc);
    }
  f.material = s.aggregate_material;
  const double bottom = s.factory_bottom;
  f.lo = Vec3(x_auger + s.auger_radius, -0.5 * W, bottom);
  f.hi = Vec3(x_front, 0.5 * W, bottom + s.factory_height);
  f.velocity = s.factory_velocity;
  factory = ParticleFactory(f, seed);
  if (world.settings.smallest_radius_to_come.size() < world.materials.size())
    world.settings.smallest_radius_to_come.resize(world.materials.size(), 0.0);
  world.settings.smallest_radius_to_come[static_cast<std::size_t>(s.aggregate_material)] =
      0.5 * factory.smallest_diameter();
  // The fill: under the screed and the tamper, what fits below their bottoms (a random placement, loose); in front
  // of the tamper the mass of a head `head_height` deep at the loose density, poured into a box from the base to
  // where a random placement at a solid fraction of 0.2 would hold it: what fits now, the rest as the pour falls
  // (Phase::Filling).
  const double rho = world.materials[static_cast<std::size_t>(s.aggregate_material)].density;
  const double x_head = x_tamper + s.tamper_length;
  x_head_ = x_head;
  factory.fill_box(world, x_head * W * s.thickness * s.loose_density, Vec3(0.0, -0.5 * W, 0.0),
                   Vec3(x_head, 0.5 * W, std::min(s.thickness, s.tamper_height)), false, 200);
  fill_mass_ = factory.inserted_mass() + (x_front - x_head) * W * s.head_height * s.loose_density;
  fill_lo_ = Vec3(x_head, -0.5 * W, 0.0);
  fill_hi_ =
      Vec3(x_front, 0.5 * W,
           std::max((fill_mass_ - factory.inserted_mass()) / (0.2 * rho * (x_front - x_head) * W), s.head_height));
  factory.fill_box(world, fill_mass_, fill_lo_, fill_hi_, false, 200);
  if (world.particles.size() == 0)
    throw InputError("[paver] no sphere of the gradation fits round the tools: widen the lane or raise head_height");
}

double Paver::max_duration() const {
  const PaverSettings& s = settings;
  return s.fill_time + s.settle_time + s.length / s.speed + 0.01;
}

double Paver::position(const World& w) const { return w.walls[wall_screed].point.x(); }

void Paver::counts(const World& w, std::size_t& moving, std::size_t& settled) const {
  moving = settled = 0;
  const double v2 = settings.moving_speed * settings.moving_speed;
  for (const Vec3& v : w.particles.v) (v.squaredNorm() > v2 ? moving : settled)++;
}

void Paver::start_settling(World& world) {
  state.phase = Phase::Settling;
  state.t_settle = world.time();
}

void Paver::start_paving(World& world) {
  state.phase = Phase::Paving;
  state.t_pave = world.time();
  for (const MotionHandle& h : travel_) h.in(world.walls).start = world.time();
  travel_hopper_.in(world.walls).start = world.time();
  for (const MotionHandle& h : vibration_) h.in(world.walls).start = world.time();
  choose_tracked(world);
}

void Paver::choose_tracked(const World& world) {
  // The `track` particles nearest the point in the middle of the lane, an auger's gap ahead of the tamper's front,
  // half way up to its bottom: what the tamper and screed work next. Ties go to the lower id.
  const PaverSettings& s = settings;
  const Vec3 at(x_head_ + 0.5 * s.auger_gap, 0.0, 0.5 * s.tamper_height);
  const Particles& P = world.particles;
  std::vector<std::pair<double, std::int64_t>> d;
  d.reserve(P.size());
  for (std::size_t p = 0; p < P.size(); ++p) d.emplace_back((P.x[p] - at).squaredNorm(), P.id[p]);
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(std::max(s.track, 0)), d.size());
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n), d.end());
  state.tracked.clear();
  for (std::size_t k = 0; k < n; ++k) state.tracked.push_back(d[k].second);
  state.rotation.assign(n, 0.0);
}

double Paver::tracked_combined(const World& w) const {
  std::vector<Vec3> omega;
  for (std::int64_t id : state.tracked) omega.push_back(w.particles.omega[w.index_of_id(id)]);
  return omega.empty() ? 0.0 : analysis::mean_combined_angular_velocity(omega);
}

void Paver::after_step(World& world) {
  const PaverSettings& s = settings;
  const double t = world.time();
  switch (state.phase) {
    case Phase::Filling:
      // The pour goes on as it falls and makes room, every 32 steps, into the upper half of the fill's box.
      if (factory.inserted_mass() < fill_mass_ && world.steps() % 32 == 0)
        factory.fill_box(world, fill_mass_, Vec3(fill_lo_.x(), fill_lo_.y(), 0.5 * fill_hi_.z()), fill_hi_, true, 30);
      if (t >= s.fill_time && factory.inserted_mass() >= fill_mass_) start_settling(world);
      if (t >= s.fill_time + 2.0)
        throw SimulationError(
            fmt::format("the paver's fill holds {:.3g} kg of the {:.3g} kg of a head {:g} m deep "
                        "after {:g} s: the tools leave too little room (lower head_height)",
                        factory.inserted_mass(), fill_mass_, s.head_height, t));
      break;
    case Phase::Settling:
      if (t >= state.t_settle + s.settle_time) start_paving(world);
      break;
    case Phase::Paving: {
      for (std::size_t k = 0; k < state.tracked.size(); ++k)  // effective rotation (Wang et al. 2021)
        state.rotation[k] += world.particles.omega[world.index_of_id(state.tracked[k])].norm() * world.dt();
      const double travelled = s.speed * (t - state.t_pave);
      factory.fill_to(world, fill_mass_ + s.mass_rate() * (t - state.t_pave), Vec3(travelled, 0.0, 0.0), true);
      if (travelled >= s.length) state.phase = Phase::Done;
      break;
    }
    case Phase::Done:
      break;
  }
}

double Paver::remaining_time(const World& w) const {
  const PaverSettings& s = settings;
  const double t = w.time();
  switch (state.phase) {
    case Phase::Filling:
      return s.fill_time - t + s.settle_time + s.length / s.speed;
    case Phase::Settling:
      return state.t_settle + s.settle_time - t + s.length / s.speed;
    case Phase::Paving:
      return state.t_pave + s.length / s.speed - t;
    case Phase::Done:
      return 0.0;
  }
  return -1.0;
}

const char* Paver::phase_name() const {
  switch (state.phase) {
    case Phase::Filling:
      return "filling";
    case Phase::Settling:
      return "settling";
    case Phase::Paving:
      return "paving";
    case Phase::Done:
      return "done";
  }
  return "?";
}

std::string Paver::status() const { return fmt::format("{}, {} particles in", phase_name(), factory.inserted()); }

std::vector<Paver::MatSample> Paver::mat(const World& w) const {
  const PaverSettings& s = settings;
  const Particles& P = w.particles;
  const double end = position(w);
  const int nb = static_cast<int>(std::floor(end / s.sample_length + 1e-9));
  std::vector<MatSample> out(static_cast<std::size_t>(std::max(nb, 0)));
  if (out.empty()) return out;
  // Columns of about the largest diameter across each box: the top of the mat is the highest sphere top in each.
  const double dcol = std::max(factory.largest_diameter(), 1e-6);
  const int nx = std::max(1, static_cast<int>(std::floor(s.sample_length / dcol)));
  const int ny = std::max(1, static_cast<int>(std::floor(s.width / dcol)));
  std::vector<double> top(out.size() * static_cast<std::size_t>(nx * ny), 0.0);
  for (std::size_t p = 0; p < P.size(); ++p) {
    const Vec3& x = P.x[p];
    if (x.x() < 0.0 || x.x() >= nb * s.sample_length) continue;
    const int b = static_cast<int>(x.x() / s.sample_length);
    const int ix = std::min(nx - 1, static_cast<int>((x.x() - b * s.sample_length) / s.sample_length * nx));
    const int iy = std::clamp(static_cast<int>((x.y() + 0.5 * s.width) / s.width * ny), 0, ny - 1);
    double& h = top[(static_cast<std::size_t>(b) * nx + ix) * ny + iy];
    h = std::max(h, x.z() + P.radius[p]);
  }
  const double rho = w.materials[static_cast<std::size_t>(s.aggregate_material)].density;
  for (int b = 0; b < nb; ++b) {
    MatSample& m = out[static_cast<std::size_t>(b)];
    m.x0 = b * s.sample_length;
    m.x1 = (b + 1) * s.sample_length;
    double sum = 0.0, sum2 = 0.0;
    const std::size_t first = static_cast<std::size_t>(b) * nx * ny;
    for (int k = 0; k < nx * ny; ++k) sum += top[first + k], sum2 += top[first + k] * top[first + k];
    const double n = nx * ny;
    m.thickness = sum / n;
    m.evenness = std::sqrt(std::max(0.0, sum2 / n - m.thickness * m.thickness));
    // Solid volume of the spheres whose centres lie in the box, below the mean top.
    double vol = 0.0;
    for (std::size_t p = 0; p < P.size(); ++p) {
      const Vec3& x = P.x[p];
      if (x.x() < m.x0 || x.x() >= m.x1 || x.z() > m.thickness) continue;
      vol += 4.0 / 3.0 * kPi * P.radius[p] * P.radius[p] * P.radius[p];
      ++m.particles;
    }
    const double box = (m.x1 - m.x0) * s.width * m.thickness;
    m.packing = box > 0.0 ? vol / box : 0.0;
    m.density = m.packing * rho;
  }
  return out;
}

namespace {

class PaverRecorder final : public Recorder {
 public:
  PaverRecorder(Paver& p, const std::string& dir, BinaryReader* resume) : p_(p), dir_(dir) {
    std::uint64_t size = 0, tracked_size = 0;
    if (resume) {
      if (resume->get<std::uint32_t>() != kFilesTag) throw InputError("the checkpoint holds no paver files' state");
      resume->get(size);
      resume->get(tracked_size);
      resume->get(next_);
    }
    const std::string header =
        "time,phase,paver_position_m,screed_vertical_n,screed_traction_n,tamper_vertical_n,tamper_traction_n,"
        "auger_vertical_n,auger_traction_n,screed_height_m,screed_angle_deg,inserted,moving,settled,"
        "inserted_mass_kg,tracked_combined_rad_s";
    paver_ = resume ? CsvWriter::reopen(dir + "/paver.csv", size) : CsvWriter(dir + "/paver.csv", header);
    const char* tracked = "time,particle,omega_x_rad_s,omega_y_rad_s,omega_z_rad_s,combined_rad_s,rotation_rad";
    tracked_ =
        resume ? CsvWriter::reopen(dir + "/tracked.csv", tracked_size) : CsvWriter(dir + "/tracked.csv", tracked);
  }
  void after_step(const World& w) override {
    const double t = w.time();
    if (t + 0.5 * w.dt() >= next_) {
      next_ += p_.settings.record_every;
      std::size_t moving, settled;
      p_.counts(w, moving, settled);
      std::string row = fmt::format("{:.9g},{},{:.9g}", t, p_.phase_name(), p_.position(w));
      for (int k = 0; k < Paver::kTools; ++k) {
        const Wall& tool = w.walls[p_.tool_wall(k)];
        // What the mat does to the tool: it carries it (up, > 0) and resists its travel (traction, > 0).
        fmt::format_to(std::back_inserter(row), ",{:.9g},{:.9g}", tool.force.z(), -tool.force.x());
      }
      fmt::format_to(std::back_inserter(row), ",{:.9g},{:.9g},{},{},{},{:.9g},{:.9g}\n",
                     w.walls[p_.wall_screed].point.z(), p_.settings.angle * 180.0 / kPi, p_.factory.inserted(), moving,
                     settled, p_.factory.inserted_mass(), p_.tracked_combined(w));
      paver_.write(row);
      std::string rows;
      for (std::size_t k = 0; k < p_.state.tracked.size(); ++k) {
        const std::int64_t id = p_.state.tracked[k];
        const Vec3& o = w.particles.omega[w.index_of_id(id)];
        fmt::format_to(std::back_inserter(rows), "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t, id, o.x(), o.y(),
                       o.z(), o.norm(), p_.state.rotation[k]);
      }
      if (!rows.empty()) tracked_.write(rows);
    }
    if (p_.finished() && !mat_written_) {
      write_mat(w);
      mat_written_ = true;
    }
  }
  void save(BinaryWriter& out) override {
    paver_.flush();
    tracked_.flush();
    out.put(kFilesTag);
    out.put<std::uint64_t>(paver_.size());
    out.put<std::uint64_t>(tracked_.size());
    out.put(next_);
  }

 private:
  void write_mat(const World& w) {
    std::string text = "x_start_m,x_end_m,thickness_m,evenness_m,packing_fraction,density_kg_m3,particles\n";
    for (const Paver::MatSample& m : p_.mat(w))
      fmt::format_to(std::back_inserter(text), "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", m.x0, m.x1,
                     m.thickness, m.evenness, m.packing, m.density, m.particles);
    write_atomic(dir_ + "/mat.csv", text);
    paver_.flush();
    tracked_.flush();
    output::write_particles_vtp(dir_ + "/paver_particles.vtp", w, {});
    output::write_walls_vtp(dir_ + "/paver_walls.vtp", w, 2.0 * p_.settings.width);
  }
  Paver& p_;
  std::string dir_;
  CsvWriter paver_, tracked_;
  double next_ = 0.0;
  bool mat_written_ = false;
};

}  // namespace

std::unique_ptr<Recorder> Paver::make_recorder(const std::string& dir, BinaryReader* resume) {
  return std::make_unique<PaverRecorder>(*this, dir, resume);
}

nlohmann::json Paver::summary(const World& w, double wall_seconds) const {
  const PaverSettings& s = settings;
  std::size_t moving, settled;
  counts(w, moving, settled);
  nlohmann::json j;
  j["phase"] = phase_name();
  j["speed_m_per_min"] = s.speed * 60.0;
  j["width_m"] = s.width;
  j["thickness_m"] = s.thickness;
  j["angle_deg"] = s.angle * 180.0 / kPi;
  j["paved_m"] = std::max(0.0, position(w));
  j["mass_rate_kg_per_s"] = s.mass_rate();
  j["loose_density_kg_m3"] = s.loose_density;
  j["inserted"] = factory.inserted();
  j["inserted_mass_kg"] = factory.inserted_mass();
  j["fill_mass_kg"] = fill_mass_;
  j["factory_waits"] = factory.waits();
  j["moving"] = moving;
  j["settled"] = settled;
  const std::vector<MatSample> m = mat(w);
  double thick = 0.0, dens = 0.0;
  for (const MatSample& x : m) thick += x.thickness, dens += x.density;
  if (!m.empty()) {
    j["mat_thickness_m"] = thick / static_cast<double>(m.size());
    j["mat_density_kg_m3"] = dens / static_cast<double>(m.size());
  }
  j["tracked"] = state.tracked;
  double rot = 0.0;
  for (double r : state.rotation) rot += r;
  if (!state.rotation.empty()) j["tracked_mean_rotation_rad"] = rot / static_cast<double>(state.rotation.size());
  j["wall_seconds"] = wall_seconds;
  return j;
}

std::string Paver::describe(const World& w) const {
  const PaverSettings& s = settings;
  (void)w;
  std::string out;
  out += fmt::format("  paver       {:g} m/min, {:g} m wide, {:g} m thick, screed at {:g} deg, {:g} m paved\n",
                     s.speed * 60.0, s.width, s.thickness, s.angle * 180.0 / kPi, s.length);
  out += fmt::format("  factory     {:.4g} kg/s ({:.4g} kg/m3 loose), {} size classes, {:g}-{:g} mm\n", s.mass_rate(),
                     s.loose_density, factory.settings().classes.size(), factory.smallest_diameter() * 1e3,
                     factory.largest_diameter() * 1e3);
  out += fmt::format("  tools       screed {:g} mm at {:g} Hz, tamper {:g} mm at {:g} Hz, auger {:g} rpm\n",
                     s.screed_amplitude * 1e3, s.screed_frequency, s.tamper_amplitude * 1e3, s.tamper_frequency,
                     s.auger_rpm);
  return out;
}

std::string Paver::results_note(const std::string& dir) const {
  return fmt::format("paver: {}/paver.csv (tool forces), {}/mat.csv (the mat behind the screed)", dir, dir);
}

void Paver::save(BinaryWriter& out) const {
  out.put(kStateTag);
  out.put(static_cast<std::int32_t>(state.phase));
  out.put(state.t_settle);
  out.put(state.t_pave);
  out.put_vector(state.tracked);
  out.put_vector(state.rotation);
  factory.save(out);
}

void Paver::restore(BinaryReader& in) {
  if (in.get<std::uint32_t>() != kStateTag) throw InputError("the checkpoint holds no paver state");
  const auto phase = in.get<std::int32_t>();
  if (phase < 0 || phase > 3) throw InputError("the checkpoint's paver phase is corrupt");
  state.phase = static_cast<Phase>(phase);
  in.get(state.t_settle);
  in.get(state.t_pave);
  in.get_vector(state.tracked);
  in.get_vector(state.rotation);
  if (state.rotation.size() != state.tracked.size()) throw InputError("the checkpoint's tracked particles are corrupt");
  factory.restore(in);
}

}  // namespace pavedem
