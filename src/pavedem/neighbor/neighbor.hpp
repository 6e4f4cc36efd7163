// Candidate contact pairs within a distance: particle-particle by cell lists (or by brute force, the O(N^2) twin used
// in tests), particle-wall by direct test. Output is sorted by (i, j) and independent of the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "pavedem/core/thread_slots.hpp"
#include "pavedem/core/types.hpp"
#include "pavedem/geometry/wall.hpp"

namespace pavedem {

enum class NeighborMethod { Cells, Brute };

/// A pair key: (i << 32) | j, so sorting keys sorts by (i, j).
using PairKey = std::uint64_t;
inline PairKey pair_key(std::uint32_t i, std::uint32_t j) { return (static_cast<PairKey>(i) << 32) | j; }
inline std::uint32_t key_first(PairKey k) { return static_cast<std::uint32_t>(k >> 32); }
inline std::uint32_t key_second(PairKey k) { return static_cast<std::uint32_t>(k & 0xffffffffu); }

class NeighborSearch {
 public:
  /// All pairs i < j with |x_i - x_j| < r_i + r_j + extra, sorted. Cells: a uniform grid in which every particle is
  /// entered into each cell its box (centre +- (r + extra/2)) overlaps, so large and small particles mix at any size
  /// ratio; a pair is tested only in the cell holding the low corner of the two boxes' intersection.
  void particle_pairs(NeighborMethod method, const std::vector<Vec3>& x, const std::vector<double>& r, double extra,
                      std::vector<PairKey>& out);
  /// All (particle, wall) pairs with a gap below `extra`, sorted.
  void wall_pairs(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<Wall>& walls,
                  double extra, std::vector<PairKey>& out);

  std::size_t cell_count() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }
  double cell_size() const { return h_; }

 private:
  void brute(const std::vector<Vec3>& x, const std::vector<double>& r, double extra, std::vector<PairKey>& out);
  void cells(const std::vector<Vec3>& x, const std::vector<double>& r, double extra, std::vector<PairKey>& out);

  // Reused between builds, so a rebuild allocates nothing once sizes have settled.
  double h_ = 0.0;
  std::vector<std::uint32_t> cell_start_, cell_items_;
  std::vector<std::int32_t> lo_, hi_;  // per particle: low and high cell coordinates (3 each)
  std::vector<ThreadList<PairKey>> thread_out_;
  std::vector<std::uint32_t> thread_count_;  // per thread and cell: entries, then first slot (cells())
};

}  // namespace pavedem
