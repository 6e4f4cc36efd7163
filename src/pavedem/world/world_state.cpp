// Saving and restoring a World's dynamic state (checkpoints).
#include <fmt/format.h>

#include <algorithm>

#include "pavedem/world/world.hpp"

namespace pavedem {

namespace {
constexpr std::uint32_t kStateTag = 0x57524c33;   // "WRL3": version 3 adds the density scaling
constexpr std::uint32_t kStateTag2 = 0x57524c32;  // "WRL2" (the automatic skin's state): read as unscaled

void save_contacts(BinaryWriter& out, const ContactSet& c) {
  out.put<std::int32_t>(c.stride);
  out.put_vector(c.i);
  out.put_vector(c.j);
  out.put_vector(c.law);
  out.put_vector(c.history);
  out.put_vector(c.active);
}

void restore_contacts(BinaryReader& in, ContactSet& c, std::size_t n_first, std::size_t n_second, int nlaws) {
  const auto stride = in.get<std::int32_t>();
  if (stride != c.stride) throw InputError("the checkpoint was written with other contact laws than this scene");
  in.get_vector(c.i);
  in.get_vector(c.j);
  in.get_vector(c.law);
  in.get_vector(c.history);
  in.get_vector(c.active);
  const std::size_t n = c.i.size();
  if (c.j.size() != n || c.law.size() != n || c.active.size() != n ||
      c.history.size() != n * static_cast<std::size_t>(stride))
    throw InputError("the checkpoint's contact list is inconsistent");
  for (std::size_t k = 0; k < n; ++k)
    if (c.i[k] >= n_first || c.j[k] >= n_second || c.law[k] < 0 || c.law[k] >= nlaws)
      throw InputError("the checkpoint's contact list does not fit this scene");
  c.force.assign(n, Vec3::Zero());
  c.torque_i.assign(n, Vec3::Zero());
  c.torque_j.assign(n, Vec3::Zero());
  c.normal_force.assign(n, 0.0);
  c.stiffness.assign(c.loads ? n : 0, 0.0);
  c.damping.assign(c.loads ? n : 0, 0.0);
  c.energy.assign(n, 0.0);
}
}  // namespace

void World::save_state(BinaryWriter& out) const {
  out.put(kStateTag);
  out.put(settings.density_scaling);  // the particles' masses below are inertial ones
  out.put(time_);
  out.put(dt_);
  out.put(skin_);
  out.put(steps_);
  out.put(rebuilds_);
  out.put(last_rebuild_step_);
  out.put(mean_diameter_);
  out.put(sorts_);
  out.put(wall_extent_);
  out.put(domain_lo_);
  out.put(domain_hi_);
  const Particles& P = particles;
  out.put_vector(P.x);
  out.put_vector(P.v);
  out.put_vector(P.omega);
  out.put_vector(P.force);
  out.put_vector(P.torque);
  out.put_vector(P.q);
  out.put_vector(P.radius);
  out.put_vector(P.mass);
  out.put_vector(P.inertia);
  out.put_vector(P.material);
  out.put_vector(P.id);
  out.put_vector(x_ref_);
  out.put_vector(index_of_id_);
  out.put<std::uint64_t>(walls.size());
  for (const Wall& w : walls) {
    out.put(w.point);
    out.put(w.axis);
    out.put(w.orientation);
    out.put(w.velocity);
    out.put(w.omega);
    out.put(w.force);
    out.put(w.torque);
    out.put(w.stiffness);
    out.put(w.damping);
    out.put<std::int32_t>(w.contacts);
    out.put<std::uint64_t>(w.motion.components.size());
    // Scenarios (the gyratory compactor) start, stop and re-pivot components during a run.
    for (const MotionComponent& m : w.motion.components) {
      out.put(m.start);
      out.put(m.end);
      out.put(m.pivot);
      out.put(m.servo_offset);
      out.put(m.servo_velocity);
    }
  }
  out.put_vector(wall_point_ref_);
  out.put_vector(wall_q_ref_);
  save_contacts(out, pp_);
  save_contacts(out, pw_);
}

void World::restore_state(BinaryReader& in) {
  const auto tag = in.get<std::uint32_t>();
  if (tag != kStateTag && tag != kStateTag2)
    throw InputError("the checkpoint holds no world state of this version (written by another pavedem?)");
  const double scaling = tag == kStateTag ? in.get<double>() : 1.0;
  if (scaling != settings.density_scaling)
    throw InputError(
        fmt::format("the checkpoint was written with simulation.density_scaling = {:g}, the scene has {:g}: "
                    "the particles' inertia would not match their weight",
                    scaling, settings.density_scaling));
  in.get(time_);
  in.get(dt_);
  in.get(skin_);
  in.get(steps_);
  in.get(rebuilds_);
  in.get(last_rebuild_step_);
  in.get(mean_diameter_);
  in.get(sorts_);
  in.get(wall_extent_);
  in.get(domain_lo_);
  in.get(domain_hi_);
  Particles& P = particles;
  const std::size_t n = P.size();
  in.get_vector(P.x);
  in.get_vector(P.v);
  in.get_vector(P.omega);
  in.get_vector(P.force);
  in.get_vector(P.torque);
  in.get_vector(P.q);
  in.get_vector(P.radius);
  in.get_vector(P.mass);
  in.get_vector(P.inertia);
  in.get_vector(P.material);
  in.get_vector(P.id);
  in.get_vector(x_ref_);
  in.get_vector(index_of_id_);
  const std::size_t m = P.x.size();
  if ((settings.growing ? m < n : m != n) || P.v.size() != m || P.omega.size() != m || P.force.size() != m ||
      P.torque.size() != m || P.q.size() != m || P.radius.size() != m || P.mass.size() != m || P.inertia.size() != m ||
      P.material.size() != m || P.id.size() != m || x_ref_.size() != m || index_of_id_.size() != m)
    throw InputError(
        fmt::format("the checkpoint holds {} particles, the scene {}{}", m, settings.growing ? "at least " : "", n));
  for (std::size_t p = 0; p < m; ++p)
    if (P.material[p] < 0 || P.material[p] >= static_cast<std::int32_t>(materials.size()) || P.id[p] < 0 ||
        P.id[p] >= static_cast<std::int64_t>(m) || index_of_id_[P.id[p]] != p)
      throw InputError("the checkpoint's particles do not fit this scene");
  if (in.get<std::uint64_t>() != walls.size()) throw InputError("the checkpoint has another number of walls");
  for (Wall& w : walls) {
    in.get(w.point);
    in.get(w.axis);
    in.get(w.orientation);
    in.get(w.velocity);
    in.get(w.omega);
    in.get(w.force);
    in.get(w.torque);
    in.get(w.stiffness);
    in.get(w.damping);
    w.contacts = in.get<std::int32_t>();
    if (in.get<std::uint64_t>() != w.motion.components.size())
      throw InputError(fmt::format("the checkpoint's wall \"{}\" moves differently from the scene's", w.name));
    for (MotionComponent& c : w.motion.components) {
      in.get(c.start);
      in.get(c.end);
      in.get(c.pivot);
      in.get(c.servo_offset);
      in.get(c.servo_velocity);
    }
  }
  in.get_vector(wall_point_ref_);
  in.get_vector(wall_q_ref_);
  if (wall_point_ref_.size() != walls.size() || wall_q_ref_.size() != walls.size())
    throw InputError("the checkpoint's wall references are inconsistent");
  prepare_laws();  // as initialize() does: derived films and reaches are not in the image
  const int nlaws = static_cast<int>(interactions.laws().size());
  pp_.stride = interactions.max_history();
  pw_.stride = wall_history_stride();
  mesh_walls_ = std::any_of(walls.begin(), walls.end(), [](const Wall& w) { return w.shape == WallShape::Mesh; });
  set_wall_radii();
  restore_contacts(in, pp_, m, m, nlaws);
  restore_contacts(in, pw_, m, walls.size(), nlaws);
  if (mesh_walls_) build_mesh_candidates(interactions.max_reach() + skin_);  // not in the image: a superset again
  pp_.radius_eff.resize(pp_.size());
  pp_.mass_eff.resize(pp_.size());
  for (std::size_t k = 0; k < pp_.size(); ++k) set_pair_constants(k);
  build_adjacency();
}

}  // namespace pavedem
