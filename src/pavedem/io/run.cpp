#include "pavedem/io/run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pavedem/io/output.hpp"

namespace pavedem::io {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = static_cast<long>(s + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
}

class Recorder {
 public:
  Recorder(const Scene& scene, const std::string& dir) : scene_(scene), dir_(dir) {
    if (scene.output.particles)
      particles_ = CsvWriter(dir + "/particles.csv", "time,id,x,y,z,vx,vy,vz,wx,wy,wz");
    energy_ = CsvWriter(dir + "/energy.csv", "time,kinetic,rotational,potential,elastic");
    walls_ = CsvWriter(dir + "/walls.csv", "time,wall,fx,fy,fz,x,y,z,tx,ty,tz,contacts");
    selected_ = scene.output.particle_ids;
  }

  void sample(const World& w) {
    const double t = w.time();
    const Particles& P = w.particles;
    if (particles_.is_open()) {
      std::string rows;
      auto row = [&](std::size_t p) {
        fmt::format_to(std::back_inserter(rows), "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t,
                       P.id[p], P.x[p].x(), P.x[p].y(), P.x[p].z(), P.v[p].x(), P.v[p].y(), P.v[p].z(),
                       P.omega[p].x(), P.omega[p].y(), P.omega[p].z());
      };
      // Rows in id order; particles may be stored in another order (World::spatial_sort).
      if (selected_.empty())
        for (std::size_t id = 0; id < P.size(); ++id) row(w.index_of_id(static_cast<std::int64_t>(id)));
      else
        for (std::int64_t id : selected_) row(w.index_of_id(id));
      particles_.write(rows);
      particles_.flush();
    }
    const Energy e = w.energy();
    energy_.write(fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t, e.kinetic, e.rotational, e.potential, e.elastic));
    energy_.flush();
    std::string rows;
    for (const Wall& wall : w.walls)
      fmt::format_to(std::back_inserter(rows), "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", t,
                     wall.name, wall.force.x(), wall.force.y(), wall.force.z(), wall.point.x(), wall.point.y(),
                     wall.point.z(), wall.torque.x(), wall.torque.y(), wall.torque.z(), wall.contacts);
    walls_.write(rows);
    walls_.flush();
  }

  void snapshot(const World& w) {
    const std::string name = fmt::format("particles_{:06}.vtp", vtk_.size());
    write_particles_vtp(dir_ + "/" + name, w);
    vtk_.push_back({w.time(), name});
    write_pvd(dir_ + "/particles.pvd", vtk_);
    if (!w.walls.empty()) {
      // Planes drawn as squares a little larger than the particle cloud.
      Vec3 lo = Vec3::Constant(1e300), hi = -lo;
      for (const Vec3& x : w.particles.x) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      const double size = w.particles.size() ? 1.5 * (hi - lo).maxCoeff() + 1e-3 : 1.0;
      const std::string wname = fmt::format("walls_{:06}.vtp", walls_vtk_.size());
      write_walls_vtp(dir_ + "/" + wname, w, size);
      walls_vtk_.push_back({w.time(), wname});
      write_pvd(dir_ + "/walls.pvd", walls_vtk_);
    }
  }

 private:
  const Scene& scene_;
  std::string dir_;
  CsvWriter particles_, energy_, walls_;
  std::vector<std::int64_t> selected_;  // ids; empty = all
  std::vector<std::pair<double, std::string>> vtk_, walls_vtk_;
};

}  // namespace

RunSummary run_scene(Scene& scene, const RunOptions& options) {
  if (options.threads > 0) omp_set_num_threads(options.threads);
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec || !fs::is_directory(options.out_dir))
    throw InputError(fmt::format("cannot create the output folder {}: {}", options.out_dir, ec.message()));
  if (::access(options.out_dir.c_str(), W_OK) != 0)
    throw InputError(fmt::format("the output folder {} is not writable", options.out_dir));

  World& world = scene.world;
  world.initialize(scene.dt);
  Recorder rec(scene, options.out_dir);
  const bool progress = scene.output.progress.value_or(::isatty(STDERR_FILENO) == 1);

  const std::size_t total = scene.steps();
  const double dt = scene.dt;
  double next_sample = 0.0, next_vtk = 0.0;
  const auto due = [&](double next) { return world.time() >= next - 0.5 * dt; };
  auto outputs = [&](bool force) {
    if (force || due(next_sample)) {
      world.check_finite();
      rec.sample(world);
      while (due(next_sample)) next_sample += scene.output.every;
    }
    if (scene.output.vtk_every > 0.0 && (force || due(next_vtk))) {
      rec.snapshot(world);
      while (due(next_vtk)) next_vtk += scene.output.vtk_every;
    }
  };

  const auto t0 = Clock::now();
  auto last_report = t0;
  std::uint64_t last_steps = 0;
  outputs(false);
  double last_sample_time = 0.0;
  for (std::size_t s = 0; s < total; ++s) {
    world.step();
    if (due(next_sample) || (scene.output.vtk_every > 0.0 && due(next_vtk))) {
      outputs(false);
      last_sample_time = world.time();
    }
    if (progress && (s & 63) == 0) {
      const auto now = Clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (since >= 1.0) {
        const double rate = static_cast<double>(world.steps() - last_steps) / since;
        std::fprintf(stderr, "\r[pavedem] t = %.6g / %.6g s | %.0f steps/s | %zu contacts | left %s   ",
                     world.time(), scene.duration, rate, world.active_contacts(),
                     hms(static_cast<double>(total - s - 1) / rate).c_str());
        std::fflush(stderr);
        last_report = now;
        last_steps = world.steps();
      }
    }
  }
  if (world.time() - last_sample_time > 0.5 * dt || total == 0) outputs(true);
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (progress) std::fprintf(stderr, "\n");

  RunSummary sum;
  sum.particles = world.particles.size();
  sum.steps = world.steps();
  sum.simulated_seconds = world.time();
  sum.wall_seconds = wall;
  sum.particle_steps_per_second = wall > 0 ? static_cast<double>(sum.particles) * sum.steps / wall : 0.0;
  nlohmann::json j;
  j["pavedem_version"] = PAVEDEM_VERSION;
  j["scene"] = scene.file;
  j["particles"] = sum.particles;
  j["steps"] = sum.steps;
  j["simulated_seconds"] = sum.simulated_seconds;
  j["wall_seconds"] = sum.wall_seconds;
  j["particle_steps_per_second"] = sum.particle_steps_per_second;
  j["dt"] = scene.dt;
  j["dt_critical"] = scene.dt_critical;
  j["dt_auto"] = scene.dt_auto;
  j["threads"] = omp_get_max_threads();
  j["seed"] = scene.seed;
  j["neighbor_rebuilds"] = world.rebuilds();
  j["skin"] = world.skin();
  j["contacts_final"] = world.active_contacts();
  j["contact_candidates_final"] = world.particle_contacts().size() + world.wall_contacts().size();
  const Energy e = world.energy();
  j["energy_final"] = {{"kinetic", e.kinetic}, {"rotational", e.rotational}, {"potential", e.potential},
                       {"elastic", e.elastic}};
  write_atomic(options.out_dir + "/summary.json", j.dump(2) + "\n");
  return sum;
}

}  // namespace pavedem::io
