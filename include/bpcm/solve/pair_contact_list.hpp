#pragma once
/// \file
/// The particle pairs of a DEM system as a struct of arrays over the Verlet candidates
/// (detect/verlet.hpp). Everything that only changes when the candidates are rebuilt — the two
/// particles, the periodic image of the second, the contact reach, the reduced mass, the
/// parameter set, the chunks that threads share out and the lists of pairs across them — is written
/// once per rebuild; the per-step narrow phase and force kernel then write the contact geometry,
/// force and torques of every candidate in place. The contact state (shear history, bonds) lives
/// beside its candidate, so no merge by key is needed between rebuilds: a candidate out of contact
/// simply restarts fresh, as a vanished contact does in solve/contact_history.hpp. At a rebuild the
/// states move to the new candidate list in one linear pass over the two sorted key lists.

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "bpcm/core/dimension.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/detect/periodic.hpp"
#include "bpcm/law/contact_kinematics.hpp"

namespace bpcm {

/// The 3^D periodic image offsets of a box: image code Σ_k (s_k + 1) 3^k for s_k ∈ {−1, 0, 1}
/// periods along axis k. One byte per candidate instead of a D-vector.
template <int D>
struct periodic_image_table {
  static constexpr int count = D == 2 ? 9 : 27;
  static constexpr std::uint8_t none = D == 2 ? 4 : 13;
  std::array<vec<D>, count> shift{};

  void build(const periodic_box<D>& box) {
    for (int c = 0; c < count; ++c) {
      int rest = c;
      for (int k = 0; k < D; ++k) {
        const int s = rest % 3 - 1;
        rest /= 3;
        shift[c][k] = box.periodic[k] ? s * box.length(k) : 0.0;
      }
    }
  }

  /// The code of an offset of whole periods (as periodic_images::map hands out).
  std::uint8_t code(const periodic_box<D>& box, const vec<D>& s) const {
    int c = 0, scale = 1;
    for (int k = 0; k < D; ++k, scale *= 3) {
      const int periods = box.periodic[k] ? static_cast<int>(std::lround(s[k] / box.length(k))) : 0;
      require(periods >= -1 && periods <= 1, "periodic image offset of ", s[k], " along axis ", k,
              " is more than one period");
      c += (periods + 1) * scale;
    }
    return static_cast<std::uint8_t>(c);
  }
};

template <int D, class State>
struct pair_contact_list {
  // Fixed between rebuilds, sorted by (a, b).
  std::vector<index> a, b;           ///< the pair, a < b
  std::vector<std::uint8_t> image;   ///< periodic image of b (periodic_image_table code)
  std::vector<double> reduced_mass;  ///< m* (the free particle's mass against a frozen one)
  std::vector<State> state;          ///< contact state, fresh while out of contact
  /// Particles are taken in chunks of consecutive indices, cut where about `pairs_per_chunk`
  /// candidates have been counted (so the chunks carry equal work, and their bounds depend on
  /// the candidate list only, never on the thread count). A pair whose two particles lie in one
  /// chunk is "internal": the chunk's thread adds its force to both. A "cross" pair (b in a
  /// later chunk) adds to a at once and leaves its force on b in its slot, which b gathers
  /// after all chunks are done.
  std::vector<std::uint8_t> cross;       ///< b lies in a later chunk than a
  std::vector<std::size_t> chunk_begin;  ///< first candidate of every chunk, then size()
  std::vector<index> offset, entries;    ///< CSR: the cross pairs of every particle b, ascending

  std::vector<std::uint8_t> active;  ///< in contact at the last step (carried with the state)
  // Written by every step; zero where not active.
  std::vector<contact_force<D>> force;  ///< on b; a takes the opposite
  std::vector<angular<D>> torque_b;     ///< torque on b of a cross pair (its slot)

  std::size_t size() const { return a.size(); }

  void clear_topology() {
    a.clear();
    b.clear();
    image.clear();
    reduced_mass.clear();
  }

  /// Sizes the force slots after the topology (and `active`, carried by key) was rebuilt.
  void reset_step_arrays() {
    const std::size_t n = size();
    force.assign(n, contact_force<D>{});
    torque_b.assign(n, dimension<D>::zero_angular());
  }

  /// Chunks, cross flags and the CSR lists of the cross pairs of every particle, ascending:
  /// the order of every particle's sum is then independent of the thread count.
  void index_by_chunk(std::size_t particles, std::size_t pairs_per_chunk) {
    require(pairs_per_chunk > 0, "pairs per chunk must be positive, got ", pairs_per_chunk);
    const std::size_t n = size();
    chunk_begin.assign(1, 0);
    cross.resize(n);
    offset.assign(particles + 1, 0);
    // Chunk bounds: a new chunk starts at the first candidate of a new particle a once the
    // current chunk holds pairs_per_chunk candidates. end_particle: first particle of the next.
    std::size_t first = 0;
    while (first < n) {
      std::size_t stop = std::min(n, first + pairs_per_chunk);
      while (stop < n && a[stop] == a[stop - 1]) ++stop;
      const index end_particle = stop < n ? a[stop] : static_cast<index>(particles);
      for (std::size_t k = first; k < stop; ++k) {
        cross[k] = static_cast<std::uint8_t>(b[k] >= end_particle);
        if (cross[k]) ++offset[static_cast<std::size_t>(b[k]) + 1];
      }
      chunk_begin.push_back(stop);
      first = stop;
    }
    for (std::size_t i = 1; i <= particles; ++i) offset[i] += offset[i - 1];
    entries.resize(static_cast<std::size_t>(offset[particles]));
    fill_.assign(offset.begin(), offset.end() - 1);
    for (std::size_t e = 0; e < n; ++e)
      if (cross[e])
        entries[static_cast<std::size_t>(fill_[static_cast<std::size_t>(b[e])]++)] =
            static_cast<index>(e);
  }

 private:
  std::vector<index> fill_;
};

}  // namespace bpcm
