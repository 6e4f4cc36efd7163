#include "pavedem/io/run.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <iterator>
#include <fstream>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pavedem/core/version.hpp"
#include "pavedem/fusion/component.hpp"
#include "pavedem/io/signals.hpp"
#include "pavedem/output/output.hpp"
#include "pavedem/scenarios/registry.hpp"

namespace pavedem::io {

namespace {

/// A resume note of scene_used.toml's header (after its prefix, kCopyResumed): where a resume took the run up and
/// one key it changed, "t = T s (step N) with --set KEY=VALUE".
std::string resume_note(double t, std::uint64_t step, const std::string& set) {
  return fmt::format("t = {:.9g} s (step {}) with --set {}", t, step, set);
}
/// Reads a resume note back; false when it is not one.
bool parse_resume_note(const std::string& note, double& t, unsigned long long& step, std::string& set) {
  int used = 0;
  if (std::sscanf(note.c_str(), "t = %lf s (step %llu) with --set %n", &t, &step, &used) != 2 || used == 0)
    return false;
  set = note.substr(static_cast<std::size_t>(used));
  return true;
}

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = static_cast<long>(s + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60);
}

// ---- run state and checkpoint files -------------------------------------------------------------------------------

using output::Series;

/// Where the output writers stand: restored on resume.
struct RunState {
  double next_sample = 0.0, next_vtk = 0.0, last_sample_time = 0.0;
  double elapsed = 0.0;                   // wall seconds of earlier sessions
  std::uint64_t csv_size[3] = {0, 0, 0};  // particles.csv (0 if not written), energy.csv, walls.csv, in bytes
  Series vtk, walls_vtk;
  std::string files;  // where the scenario's recorder and its components' files stand (their save()s)
};

constexpr char kMagic[8] = {'P', 'V', 'D', 'M', 'C', 'K', 'P', 'T'};
/// 4: the scenario's state, its components' and its files' after the run's own, each written by its owner.
constexpr std::uint32_t kFormat = 4;
using output::get_series;
using output::put_series;

std::string checkpoint_image(const Scene& scene, const RunState& st) {
  BinaryWriter w;
  w.put_string(version());
  w.put_string(version_line());
  w.put_string(fs::absolute(scene.file).string());
  w.put_string(scene.text);
  w.put<std::uint64_t>(scene.overrides.size());
  for (const auto& o : scene.overrides) w.put_string(o);
  w.put(st.next_sample);
  w.put(st.next_vtk);
  w.put(st.last_sample_time);
  w.put(st.elapsed);
  for (auto v : st.csv_size) w.put(v);
  put_series(w, st.vtk);
  put_series(w, st.walls_vtk);
  w.put_string(st.files);
  scene.world.save_state(w);
  if (scene.scenario) {
    scene.scenario->save(w);
    for (const auto& c : scene.scenario->components) c->save(w);
  }
  BinaryWriter file;
  for (char c : kMagic) file.put(c);
  file.put(kFormat);
  file.put<std::uint32_t>(0);
  file.put<std::uint64_t>(w.data().size());
  file.put<std::uint64_t>(fnv1a(w.data().data(), w.data().size()));
  file.data() += w.data();
  return std::move(file.data());
}

struct LoadedCheckpoint {
  std::string scene_path, scene_text;
  std::vector<std::string> overrides;
  RunState state;
  std::string payload;  // kept for the world state
  std::size_t world_offset = 0;
};

LoadedCheckpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: no checkpoint here (cannot open it)", path));
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t header = 8 + 4 + 4 + 8 + 8;
  if (data.size() < header || std::memcmp(data.data(), kMagic, 8) != 0)
    throw InputError(fmt::format("{}: not a pavedem checkpoint", path));
  BinaryReader h(data.data() + 8, header - 8);
  const auto format = h.get<std::uint32_t>();
  h.get<std::uint32_t>();
  const auto size = h.get<std::uint64_t>();
  const auto sum = h.get<std::uint64_t>();
  if (format != kFormat)
    throw InputError(fmt::format("{}: checkpoint format {} (this pavedem reads format {})", path, format, kFormat));
  if (size != data.size() - header)
    throw InputError(fmt::format("{}: the checkpoint is truncated ({} of {} bytes)", path, data.size() - header, size));
  if (fnv1a(data.data() + header, size) != sum)
    throw InputError(fmt::format("{}: the checkpoint is corrupt (checksum mismatch); it is not used", path));
  LoadedCheckpoint c;
  c.payload = data.substr(header);
  BinaryReader r(c.payload.data(), c.payload.size());
  const std::string written_by = r.get_string();
  const std::string written_line = r.get_string();
  if (written_by != version())
    throw InputError(
        fmt::format("{}: written by pavedem {} (built as {}), this is pavedem {}; resume it with that "
                    "version",
                    path, written_by, written_line, version_line()));
  c.scene_path = r.get_string();
  c.scene_text = r.get_string();
  const auto no = r.get<std::uint64_t>();
  if (no > 100000) throw InputError(fmt::format("{}: the checkpoint is corrupt", path));
  for (std::uint64_t k = 0; k < no; ++k) c.overrides.push_back(r.get_string());
  r.get(c.state.next_sample);
  r.get(c.state.next_vtk);
  r.get(c.state.last_sample_time);
  r.get(c.state.elapsed);
  for (auto& v : c.state.csv_size) r.get(v);
  get_series(r, c.state.vtk);
  get_series(r, c.state.walls_vtk);
  c.state.files = r.get_string();
  c.world_offset = c.payload.size() - static_cast<std::size_t>(r.remaining());
  return c;
}

// ---- output writers -----------------------------------------------------------------------------------------------

/// The files every run writes: particles.csv, energy.csv, walls.csv and the VTK series of [output] vtk_every.
class RunRecorder {
 public:
  /// `resume`: reopen the files of an earlier session, cut back to where its checkpoint left them.
  RunRecorder(const Scene& scene, const std::string& dir, const RunState* resume) : dir_(dir) {
    auto open = [&](const char* name, const char* header, int k) {
      const std::string path = dir + "/" + name;
      if (resume) return CsvWriter::reopen(path, resume->csv_size[k]);
      return CsvWriter(path, header);
    };
    if (scene.output.particles) particles_ = open("particles.csv", "time,id,x,y,z,vx,vy,vz,wx,wy,wz", 0);
    energy_ = open("energy.csv", "time,kinetic,rotational,potential,elastic", 1);
    walls_ = open("walls.csv", "time,wall,fx,fy,fz,x,y,z,tx,ty,tz,contacts", 2);
    selected_ = scene.output.particle_ids;
    if (resume) vtk_ = resume->vtk, walls_vtk_ = resume->walls_vtk;
  }

  void sample(const World& w) {
    const double t = w.time();
    const Particles& P = w.particles;
    if (particles_.is_open()) {
      std::string rows;
      auto row = [&](std::size_t p) {
        fmt::format_to(std::back_inserter(rows),
                       "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t, P.id[p],
                       P.x[p].x(), P.x[p].y(), P.x[p].z(), P.v[p].x(), P.v[p].y(), P.v[p].z(), P.omega[p].x(),
                       P.omega[p].y(), P.omega[p].z());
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
    energy_.write(
        fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", t, e.kinetic, e.rotational, e.potential, e.elastic));
    energy_.flush();
    std::string rows;
    for (const Wall& wall : w.walls)
      fmt::format_to(std::back_inserter(rows),
                     "{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{}\n", t, wall.name,
                     wall.force.x(), wall.force.y(), wall.force.z(), wall.point.x(), wall.point.y(), wall.point.z(),
                     wall.torque.x(), wall.torque.y(), wall.torque.z(), wall.contacts);
    walls_.write(rows);
    walls_.flush();
  }

  void snapshot(const World& w) {
    const std::string name = fmt::format("particles_{:06}.vtp", vtk_.size());
    output::write_particles_vtp(dir_ + "/" + name, w);
    vtk_.push_back({w.time(), name});
    output::write_pvd(dir_ + "/particles.pvd", vtk_);
    if (!w.walls.empty()) {
      // Planes drawn as squares a little larger than the particle cloud.
      Vec3 lo = Vec3::Constant(1e300), hi = -lo;
      for (const Vec3& x : w.particles.x) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
      const double size = w.particles.size() ? 1.5 * (hi - lo).maxCoeff() + 1e-3 : 1.0;
      const std::string wname = fmt::format("walls_{:06}.vtp", walls_vtk_.size());
      output::write_walls_vtp(dir_ + "/" + wname, w, size);
      walls_vtk_.push_back({w.time(), wname});
      output::write_pvd(dir_ + "/walls.pvd", walls_vtk_);
    }
  }

  /// Records where the writers stand (after a flush) into `st`.
  void mark(RunState& st) const {
    st.csv_size[0] = particles_.is_open() ? particles_.size() : 0;
    st.csv_size[1] = energy_.size();
    st.csv_size[2] = walls_.size();
    st.vtk = vtk_;
    st.walls_vtk = walls_vtk_;
  }

 private:
  std::string dir_;
  CsvWriter particles_, energy_, walls_;
  std::vector<std::int64_t> selected_;  // ids; empty = all
  Series vtk_, walls_vtk_;
};

void check_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(fmt::format("cannot create the output folder {}: {}", dir, ec.message()));
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(fmt::format("the output folder {} is not writable", dir));
}

/// The run's wall clock, earlier sessions included, for the scenario's timing figures.
class LoopClock final : public RunClock {
 public:
  LoopClock(double before, Clock::time_point t0) : before_(before), t0_(t0) {}
  double elapsed() const override { return before_ + std::chrono::duration<double>(Clock::now() - t0_).count(); }

 private:
  double before_;
  Clock::time_point t0_;
};

/// The time loop shared by a fresh run and a resumed one.
RunSummary run_loop(Scene& scene, const RunOptions& options, RunState st, bool resumed) {
  if (options.threads > 0) omp_set_num_threads(options.threads);
  World& world = scene.world;
  Scenario* scenario = scene.scenario.get();
  RunRecorder rec(scene, options.out_dir, resumed ? &st : nullptr);
  std::unique_ptr<Recorder> srec;
  if (scenario) {
    BinaryReader files(st.files.data(), st.files.size());
    srec = scenario->make_recorder(options.out_dir, resumed ? &files : nullptr);
    for (const auto& c : scenario->components) {
      c->open_files(options.out_dir, resumed ? &files : nullptr);
      c->set_interrupt([] { return StopSignals::received() != 0; });
    }
  }
  auto mark = [&] {
    rec.mark(st);
    if (!srec) return;
    BinaryWriter files;
    srec->save(files);
    for (const auto& c : scenario->components) c->save_files(files);
    st.files = std::move(files.data());
  };
  // The progress line: redrawn in place every second on a terminal; in a log (stderr not a terminal), a line of its
  // own every 30 s, so that a batch job's log shows where the run stands without filling up.
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const bool progress = scene.output.progress.value_or(true);
  const double progress_every = scene.output.progress_every > 0.0 ? scene.output.progress_every : tty ? 1.0 : 30.0;
  bool line_open = false;  // a terminal line drawn and not yet ended
  StopSignals signals(options.handle_signals);
  const std::string ckpt_path = options.out_dir + "/" + kCheckpointFile;

  const std::size_t total = scene.steps();
  const double dt = scene.dt;
  const auto due = [&](double next) { return world.time() >= next - 0.5 * dt; };
  std::string last_good;  // checkpoint image of the last sample that passed the stability checks
  const auto t0 = Clock::now();
  const LoopClock clock(st.elapsed, t0);
  auto elapsed = [&] { return clock.elapsed(); };
  if (scenario) scenario->set_clock(&clock);
  auto write_checkpoint = [&] {
    mark();
    RunState now = st;
    now.elapsed = elapsed();
    write_atomic(ckpt_path, checkpoint_image(scene, now));
  };
  auto outputs = [&](bool force) {
    if (force || due(st.next_sample)) {
      if (const std::string problem = world.stability_problem(scene.max_overlap); !problem.empty()) {
        std::string kept = "no checkpoint was kept (the first sample already failed)";
        if (!last_good.empty()) {
          write_atomic(ckpt_path, last_good);
          kept = fmt::format("the last good state is kept in {}", ckpt_path);
        }
        throw SimulationError(fmt::format("{}; {}", problem, kept));
      }
      rec.sample(world);
      while (due(st.next_sample)) st.next_sample += scene.output.every;
    }
    if (scene.output.vtk_every > 0.0 && (force || due(st.next_vtk))) {
      rec.snapshot(world);
      while (due(st.next_vtk)) st.next_vtk += scene.output.vtk_every;
    }
    st.last_sample_time = world.time();
    mark();
    RunState now = st;
    now.elapsed = elapsed();
    last_good = checkpoint_image(scene, now);
  };

  double next_ckpt_sim = options.checkpoint_sim > 0 ? world.time() + options.checkpoint_sim : 0.0;
  double next_ckpt_wall = options.checkpoint_wall;
  auto last_report = t0;
  std::uint64_t last_steps = world.steps();
  if (!resumed) outputs(false);
  const bool finished_before = scenario && scenario->finished();  // resumed after the scenario's end
  for (std::size_t s = world.steps(); s < total && !finished_before; ++s) {
    world.step();
    bool stop = false;
    if (scenario) {
      scenario->after_step(world);
      srec->after_hook(world);
      for (const auto& c : scenario->components) c->after_step(world, *scenario);
      srec->after_step(world);
      stop = scenario->finished();
      for (const auto& c : scenario->components) stop = stop || c->wants_stop();
    }
    if (due(st.next_sample) || (scene.output.vtk_every > 0.0 && due(st.next_vtk))) outputs(false);
    if (options.checkpoint_sim > 0 && due(next_ckpt_sim)) {
      write_checkpoint();
      while (due(next_ckpt_sim)) next_ckpt_sim += options.checkpoint_sim;
    }
    if (options.checkpoint_wall > 0 && (s & 63) == 0 &&
        std::chrono::duration<double>(Clock::now() - t0).count() >= next_ckpt_wall) {
      write_checkpoint();
      next_ckpt_wall += options.checkpoint_wall;
    }
    if (StopSignals::received()) {
      write_checkpoint();
      if (line_open) std::fprintf(stderr, "\n");
      throw InterruptedError(
          fmt::format("stopped by signal {} at t = {:.9g} s (step {}); checkpoint written to {}; "
                      "continue with: pavedem resume {}",
                      StopSignals::received(), world.time(), world.steps(), ckpt_path, options.out_dir));
    }
    if (progress && (s & 63) == 0) {
      const auto now = Clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (since >= progress_every) {
        const double rate = static_cast<double>(world.steps() - last_steps) / since;
        std::string status;
        if (scenario) {
          status = " | " + scenario->status();
          for (const auto& c : scenario->components)
            if (const std::string cs = c->status(); !cs.empty()) status += " | " + cs;
        }
        // Time left: by the scenario's own reckoning where it has one (the gyrations left), else to the duration.
        const double left_sim = scenario ? scenario->remaining_time(world) : -1.0;
        const double left = left_sim >= 0.0 ? left_sim / (rate * dt) : static_cast<double>(total - s - 1) / rate;
        std::fprintf(stderr, "%s[pavedem] t = %.6g / %.6g s | %.0f steps/s | %zu contacts%s | left %s%s",
                     tty ? "\r" : "", world.time(), scene.duration, rate, world.active_contacts(), status.c_str(),
                     hms(left).c_str(), tty ? "   " : "\n");
        line_open = tty;
        std::fflush(stderr);
        last_report = now;
        last_steps = world.steps();
      }
    }
    if (stop) break;
  }
  if (world.time() - st.last_sample_time > 0.5 * dt || total == 0) outputs(true);
  const double wall = elapsed();
  if (line_open) std::fprintf(stderr, "\n");

  RunSummary sum;
  sum.particles = world.particles.size();
  sum.steps = world.steps();
  sum.simulated_seconds = world.time();
  sum.wall_seconds = wall;
  sum.particle_steps_per_second = wall > 0 ? static_cast<double>(sum.particles) * sum.steps / wall : 0.0;
  nlohmann::json j;
  j["pavedem_version"] = version();
  j["git_commit"] = git_commit();
  j["git_modified"] = git_modified();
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
  j["resumed"] = resumed;
  if (!options.resume_overrides.empty()) j["resumed_with"] = options.resume_overrides;
  if (!options.resume_notes.empty()) {
    // Every resume with --set, in order, grouped by where it took up the run: {time_s, step, set: [KEY=VALUE]}.
    nlohmann::json list = nlohmann::json::array();
    for (const std::string& note : options.resume_notes) {
      double t = 0.0;
      unsigned long long step = 0;
      std::string set;
      if (!parse_resume_note(note, t, step, set)) continue;
      if (list.empty() || list.back()["step"] != step || list.back()["time_s"] != t)
        list.push_back({{"time_s", t}, {"step", step}, {"set", nlohmann::json::array()}});
      list.back()["set"].push_back(set);
    }
    j["resumes"] = list;
  }
  j["neighbor_rebuilds"] = world.rebuilds();
  j["skin"] = world.skin();
  j["contacts_final"] = world.active_contacts();
  j["contact_candidates_final"] = world.particle_contacts().size() + world.wall_contacts().size();
  const Energy e = world.energy();
  j["energy_final"] = {
      {"kinetic", e.kinetic}, {"rotational", e.rotational}, {"potential", e.potential}, {"elastic", e.elastic}};
  if (scenario) {
    j["scenario"] = scenario->name();
    j[scenario->name()] = scenario->summary(world, wall);
    for (const auto& c : scenario->components) j[c->name()] = c->summary();
  }
  write_atomic(options.out_dir + "/summary.json", j.dump(2) + "\n");
  return sum;
}

}  // namespace

void parse_checkpoint_every(const std::string& text, RunOptions& options) {
  std::string num = text;
  double scale = 0.0;  // 0: simulated seconds
  if (num.size() > 3 && num.substr(num.size() - 3) == "min")
    num.resize(num.size() - 3), scale = 60.0;
  else if (!num.empty() && num.back() == 's')
    num.pop_back();
  char* end = nullptr;
  const double v = std::strtod(num.c_str(), &end);
  if (num.empty() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
    throw InputError(
        fmt::format("--checkpoint-every '{}': expected simulated seconds (e.g. 0.05 or 0.05s) or wall "
                    "minutes (e.g. 10min)",
                    text));
  if (scale > 0.0)
    options.checkpoint_wall = v * scale;
  else
    options.checkpoint_sim = v;
}

/// Refuses a run whose files will clearly not fit on the output folder's file system.
void check_space(const Scene& scene, const RunOptions& options) {
  struct statvfs fs_info;
  if (::statvfs(options.out_dir.c_str(), &fs_info) != 0) return;
  const double free_bytes = static_cast<double>(fs_info.f_bavail) * static_cast<double>(fs_info.f_frsize);
  const double n = static_cast<double>(scene.world.particles.size());
  const double rows = scene.output.particle_ids.empty() ? n : static_cast<double>(scene.output.particle_ids.size());
  const double samples = scene.duration / scene.output.every + 2.0;
  const double csv = (scene.output.particles ? rows * 110.0 : 0.0) * samples +
                     (80.0 + 120.0 * static_cast<double>(scene.world.walls.size())) * samples;
  const double vtk = scene.output.vtk_every > 0 ? (scene.duration / scene.output.vtk_every + 2.0) * n * 140.0 : 0.0;
  const double ckpt = (options.checkpoint_sim > 0 || options.checkpoint_wall > 0 ? 2.0 : 1.0) * n * 600.0;
  const double need = csv + vtk + ckpt;
  if (need > free_bytes)
    throw InputError(
        fmt::format("the output folder {} has {:.3g} MB free, and this run will write about {:.3g} MB "
                    "(CSV {:.3g} MB, VTK {:.3g} MB, checkpoints {:.3g} MB): free space, or write less "
                    "([output] every, particles, particle_ids, vtk_every)",
                    options.out_dir, free_bytes / 1e6, need / 1e6, csv / 1e6, vtk / 1e6, ckpt / 1e6));
}

namespace {
// The header of scene_used.toml: what run_scene() writes above the scene's text, and what resume_run() adds below
// it. resume_run() finds its end by these line prefixes.
constexpr const char* kCopyScene = "# The scene of this run: ";
constexpr const char* kCopyOverride = "# with --set ";
constexpr const char* kCopyResumed = "# resumed at ";
}  // namespace

namespace {
/// The files pavedem writes into a run folder: the run's and the analysis' (below), and those of every scenario and
/// component known (their registry entries list them), by name or pattern.
bool is_pavedem_file(const std::string& name) {
  static const char* const own[] = {"particles.csv",
                                    "energy.csv",
                                    "walls.csv",
                                    "summary.json",
                                    kSceneCopyFile,
                                    kCheckpointFile,
                                    "particles.pvd",
                                    "walls.pvd",
                                    "particles_*.vtp",
                                    "walls_*.vtp",
                                    "contacts_*.vtp",
                                    "contacts_*.csv",
                                    "analysis.json",
                                    "relative_rotation.csv",
                                    "particle_stress.csv",
                                    "force_pdf.csv",
                                    "directional_force.csv",
                                    "report.html",
                                    ".report.py",
                                    "relative_rotation.png",
                                    "percent_relative_rotation.png",
                                    "sensor_stress.png",
                                    "force_pdf.png",
                                    "directional_force.png"};
  std::string n = name;
  if (n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0) n.resize(n.size() - 4);  // an interrupted write
  for (const char* k : own)
    if (file_matches(k, n)) return true;
  for (const ScenarioEntry& e : scenarios())
    for (const std::string& k : e.files)
      if (file_matches(k, n)) return true;
  for (const ComponentEntry& e : components())
    for (const std::string& k : e.files)
      if (file_matches(k, n)) return true;
  return false;
}

/// A fresh run's folder: refused when it holds another run's results, unless `overwrite`, which removes pavedem's
/// own files there first (never the scene being run, which may be a run folder's scene_used.toml).
void prepare_folder(const Scene& scene, const RunOptions& options) {
  const fs::path dir(options.out_dir);
  std::vector<fs::path> ours;
  bool results = false;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file(ec) || !is_pavedem_file(name)) continue;
    if (fs::exists(scene.file, ec) && fs::equivalent(e.path(), scene.file, ec)) continue;
    ours.push_back(e.path());
    if (name == "summary.json" || name == "energy.csv" || name == kSceneCopyFile || name == kCheckpointFile)
      results = true;
  }
  if (results && !options.overwrite)
    throw InputError(
        fmt::format("the output folder {} holds the results of another run (its summary.json, "
                    "energy.csv, scene_used.toml or checkpoint.bin): choose another --out, add "
                    "--overwrite to replace them, or continue that run with `pavedem resume {}`",
                    options.out_dir, options.out_dir));
  for (const fs::path& p : ours) fs::remove(p, ec);
}
}  // namespace

RunSummary run_scene(Scene& scene, const RunOptions& options) {
  check_folder(options.out_dir);
  prepare_folder(scene, options);
  check_space(scene, options);
  std::error_code ec;
  // The inputs used, beside the outputs (report.html shows them): the scene text and the --set overrides.
  {
    const fs::path copy = fs::path(options.out_dir) / kSceneCopyFile;
    if (!(fs::exists(copy) && fs::exists(scene.file) && fs::equivalent(copy, scene.file, ec))) {
      std::string head = fmt::format("{}{}\n", kCopyScene, scene.file);
      for (const std::string& o : scene.overrides) head += fmt::format("{}{}\n", kCopyOverride, o);
      write_atomic(copy.string(), head + scene.text);
    }
  }
  scene.world.initialize(scene.dt);
  if (scene.scenario)
    for (const auto& c : scene.scenario->components) c->open(*scene.scenario);
  return run_loop(scene, options, RunState{}, false);
}

RunSummary resume_run(const std::string& run_dir, RunOptions options) {
  options.out_dir = run_dir;
  check_folder(run_dir);
  const std::string path = run_dir + "/" + kCheckpointFile;
  LoadedCheckpoint c = read_checkpoint(path);
  std::vector<std::string> overrides = c.overrides;
  overrides.insert(overrides.end(), options.resume_overrides.begin(), options.resume_overrides.end());
  Scene scene = load_scene(c.scene_path, overrides, &c.scene_text);
  BinaryReader r(c.payload.data() + c.world_offset, c.payload.size() - c.world_offset);
  try {
    scene.world.restore_state(r);
    if (!options.sensor_stream.empty())
      fusion::fuse_from_stream(scene.scenario.get(), options.sensor_stream, "the run in " + run_dir, false);
    if (Scenario* sc = scene.scenario.get()) {
      sc->restore(r);
      for (const auto& c : sc->components) {
        c->open(*sc);
        c->restore(r);
      }
    }
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", path, e.what()));
  }
  if (scene.world.dt() != scene.dt)
    throw InputError(fmt::format(
        "{}: the time step differs from the scene's; the scene changed{}", path,
        options.resume_overrides.empty()
            ? ""
            : fmt::format(", or a --set changed it (add --set simulation.dt={:.17g}, the run's)", scene.world.dt())));
  {
    // The scene copy beside the outputs says which inputs the run went on with from where: run_scene()'s header,
    // then one note per resume --set. A resume from an earlier checkpoint than a note's redoes the run from there,
    // so notes taken up at or after this checkpoint's step no longer describe the files and are dropped.
    const std::string copy = run_dir + "/" + kSceneCopyFile;
    std::string text;
    if (std::ifstream in(copy); in) text.assign(std::istreambuf_iterator<char>(in), {});
    std::string head;
    std::size_t at = 0;
    bool dropped = false;
    while (at < text.size()) {
      const std::size_t eol = text.find('\n', at);
      const std::size_t next = eol == std::string::npos ? text.size() : eol + 1;
      const std::string line = text.substr(at, next - at);
      if (line.rfind(kCopyResumed, 0) == 0) {
        const std::string note = line.substr(std::strlen(kCopyResumed), line.find('\n') - std::strlen(kCopyResumed));
        double t = 0.0;
        unsigned long long step = 0;
        std::string set;
        if (parse_resume_note(note, t, step, set) && step >= scene.world.steps()) {
          dropped = true;
        } else {
          head += line;
          options.resume_notes.push_back(note);
        }
      } else if (line.rfind(kCopyScene, 0) == 0 || line.rfind(kCopyOverride, 0) == 0) {
        head += line;
      } else {
        break;  // the scene's own text
      }
      at = next;
    }
    for (const std::string& o : options.resume_overrides) {
      const std::string note = resume_note(scene.world.time(), scene.world.steps(), o);
      head += fmt::format("{}{}\n", kCopyResumed, note);
      options.resume_notes.push_back(note);
    }
    if (dropped || !options.resume_overrides.empty()) write_atomic(copy, head + text.substr(at));
  }
  return run_loop(scene, options, c.state, true);
}

}  // namespace pavedem::io
