// The paver: a mat of asphalt mix laid on a base and pre-compacted by the paver's auger, tamper and screed (Liu et
// al. 2022; Wang et al. 2021). The machine is made of walls: the base (a plane), two side fences (planes), a start
// block behind the mat (a plane), the hopper's front (a plane travelling with the paver), and the tools as mesh
// walls (built-in shapes, geometry/shapes.hpp) with motion components: the auger turns about its axis, the tamper
// and the screed vibrate vertically, and all three travel at the paving speed once paving starts. A particle factory
// (factory.hpp) fills the region between the auger and the hopper's front at the mass rate that paving needs,
// speed x width x thickness x loose density, travelling with the paver. `track` particles are followed from the
// start of paving (tracked.csv).
//
// Frame: x is the paving direction, y across the lane (the fences at y = +-width/2), z up from the base (z = 0).
// At the start the screed's trailing edge stands at x = 0 over the start block's face, the tamper in front of the
// screed, the auger in front of the tamper; the mat is laid behind the screed, at x < its trailing edge.
//
// Phases (simulated time):
//   filling   the fill is poured loose, without overlap, round the tools: under the screed and tamper what fits
//             below their bottoms, in front of the tamper up to the hopper's front the mass of a head `head_height`
//             deep at the loose density; what fits when the scene is built, the rest as the pour falls, for
//             `fill_time` at least and until it is all in;
//   settling  gravity only for `settle_time` more;
//   paving    the tools travel at `speed` and vibrate, the factory follows and inserts at the mass rate, until the
//             screed's trailing edge has moved `length`;
//   done      the run ends; mat.csv samples the mat behind the screed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pavedem/config/section.hpp"
#include "pavedem/core/binary.hpp"
#include "pavedem/mix/mix.hpp"
#include "pavedem/scenario/reading.hpp"
#include "pavedem/scenario/scenario.hpp"
#include "pavedem/scenarios/paver/factory.hpp"
#include "pavedem/world/world.hpp"

namespace pavedem {

struct PaverSettings {
  int tool_material = 0, base_material = 0, aggregate_material = 0;
  double speed = 5.0 / 60.0;   ///< paving speed, m/s (the scene gives m/min)
  double width = 0.2;          ///< between the fences, m
  double thickness = 0.05;     ///< the screed's trailing edge above the base, m
  double angle = kPi / 180.0;  ///< the screed's paving (attack) angle, rad: its leading edge higher
  double length = 0.3;         ///< paved length, m: the run ends when the screed has travelled it
  double loose_density = 0.0;  ///< of the mix ahead of the screed, kg/m^3 (0: 0.55 x the aggregate's density)
  double fill_time = 0.15, settle_time = 0.1;  ///< s
  /// The fill: loose mix poured from the start block to the hopper's front, round the tools, as much as lies
  /// `head_height` deep at the loose density (0: the auger's axis height).
  double head_height = 0.0;
  double auger_height = 0.0;  ///< its axis above the base, m (0: thickness + auger_radius)
  // Tools (sizes along x and z; each spans the width). The papers' vibrations: Liu et al. 2022.
  double screed_length = 0.12, screed_depth = 0.02;        ///< m
  double screed_amplitude = 0.01, screed_frequency = 20;   ///< m, Hz
  double tamper_length = 0.02, tamper_depth = 0.06;        ///< m
  double tamper_amplitude = 0.008, tamper_frequency = 30;  ///< m, Hz
  double tamper_height = 0.0;  ///< its bottom above the base at rest, m (0: 1.1 x thickness)
  double gap = 0.003;          ///< between the tamper and the screed, m
  double auger_radius = 0.03, auger_shaft = 0.008, auger_pitch = 0.05;  ///< flight, shaft radius, pitch, m
  double auger_rpm = 60.0;
  double auger_gap = 0.02;       ///< between the tamper's front and the auger's flights, m
  double factory_length = 0.1;   ///< the factory's region along x, in front of the auger's axis, m
  double factory_height = 0.06;  ///< and its height, m, from its bottom (`factory_bottom`, 0: 1.5 x thickness)
  double factory_bottom = 0.0;
  Vec3 factory_velocity = Vec3(0.0, 0.0, -0.5);  ///< m/s
  double record_every = 0.005;                   ///< s between rows of paver.csv
  double sample_length = 0.05;                   ///< m of each sampling box of mat.csv
  double moving_speed = 0.01;                    ///< m/s: a particle faster than this is moving, else settled
  /// Particles tracked from the start of paving (Liu et al. 2022 follow ten): those nearest the middle of the head
  /// of material in front of the tamper, half way up to its bottom.
  int track = 10;
  double mass_rate() const { return speed * width * thickness * loose_density; }  ///< kg/s
};

class Paver final : public Scenario {
 public:
  PaverSettings settings;
  MixDesign mix;  ///< the gradation; the coarse classes are inserted (the fines are omitted)
  ParticleFactory factory;

  enum class Phase : std::int32_t { Filling = 0, Settling = 1, Paving = 2, Done = 3 };
  struct State {
    Phase phase = Phase::Filling;
    double t_settle = -1.0, t_pave = -1.0;  ///< s
    std::vector<std::int64_t> tracked;      ///< ids of the tracked particles, chosen when paving starts
    std::vector<double> rotation;           ///< per tracked particle: the time integral of |omega| since then, rad
  } state;
  std::size_t wall_base = 0, wall_screed = 0, wall_tamper = 0, wall_auger = 0;
  static constexpr int kTools = 3;
  const char* tool_name(int k) const { return k == 0 ? "screed" : k == 1 ? "tamper" : "auger"; }
  std::size_t tool_wall(int k) const { return k == 0 ? wall_screed : k == 1 ? wall_tamper : wall_auger; }

  // Scenario
  const char* name() const override { return "paver"; }
  void build(World& world, std::uint64_t seed) override;
  double max_duration() const override;
  void after_step(World& world) override;
  bool finished() const override { return state.phase == Phase::Done; }
  double remaining_time(const World& w) const override;
  std::string status() const override;
  std::unique_ptr<Recorder> make_recorder(const std::string& dir, BinaryReader* resume) override;
  nlohmann::json summary(const World& w, double wall_seconds) const override;
  std::string describe(const World& w) const override;
  std::string results_note(const std::string& dir) const override;
  void save(BinaryWriter& out) const override;
  void restore(BinaryReader& in) override;

  const char* phase_name() const;
  /// How far the paver has travelled, m.
  double position(const World& w) const;
  /// Particles moving faster than `moving_speed`, and the others.
  void counts(const World& w, std::size_t& moving, std::size_t& settled) const;
  /// One sampling box of the mat behind the screed.
  struct MatSample {
    double x0 = 0.0, x1 = 0.0;
    double thickness = 0.0;  ///< mean top of the mat over the box's columns, m
    double evenness = 0.0;   ///< standard deviation of the columns' tops, m
    double packing = 0.0;    ///< solid fraction up to the mean top
    double density = 0.0;    ///< kg/m^3, up to the mean top
    std::size_t particles = 0;
  };
  /// The mat from the start block to a screed length behind the screed's trailing edge, in boxes of
  /// `sample_length`.
  std::vector<MatSample> mat(const World& w) const;
  /// The mean over the tracked particles of each one's combined angular velocity |omega| (rad/s; Liu et al. 2022:
  /// per particle, then averaged), 0 before paving.
  double tracked_combined(const World& w) const;

 private:
  void start_settling(World& world);
  void start_paving(World& world);
  void choose_tracked(const World& world);
  MotionHandle travel_[kTools], travel_hopper_, vibration_[2];
  double x_head_ = 0.0;     ///< the tamper's front at the start, m
  double fill_mass_ = 0.0;  ///< kg of the fill
  Vec3 fill_lo_, fill_hi_;  ///< its box, m
};

/// Reads [paver] and [mix] (docs/config.md, "Paver"); null when they have errors (reported).
std::unique_ptr<Scenario> read_paver(config::Section& top, SceneContext& ctx);

}  // namespace pavedem
