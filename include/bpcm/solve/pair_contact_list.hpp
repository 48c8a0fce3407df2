#pragma once
/// \file
/// The particle pairs of a DEM system as a struct of arrays over the Verlet candidates
/// (detect/verlet.hpp). Everything that only changes when the candidates are rebuilt — the two
/// particles, the periodic image of the second, the contact reach, the reduced mass, the
/// parameter set, the chunks that threads share out and the lists of pairs across them — is written
/// once per rebuild; the per-step narrow phase and force kernel then write the contact geometry,
/// force and torques of every candidate in place. The contact state (shear history, bonds) lives
/// beside its candidate, so no merge by key is needed between rebuilds: a candidate out of contact
/// simply restarts fresh, as a vanished contact does in law/contact_history.hpp. At a rebuild the
/// states move to the new candidate list in one linear pass over the two sorted key lists.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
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
  /// Particles are taken in chunks of `particles_per_chunk` consecutive indices (so the chunk
  /// bounds depend on the particle count only: not on the thread count, and not on which
  /// candidates the broad phase found). A pair whose two particles lie in one chunk is
  /// "internal": the chunk's thread adds its force to both. A "cross" pair (b in a later chunk)
  /// adds to a at once and leaves its force and torque on b in its share slot. The slots are
  /// grouped by b's chunk and, within a group, in candidate order: a chunk's thread writes its
  /// cross pairs' slots in runs, and after all chunks every chunk adds the shares of its group
  /// to its particles in one sequential pass (the order of every sum is the candidate order).
  std::vector<std::int32_t> slot;        ///< share slot of a cross pair, −1 for an internal one
  std::vector<std::size_t> chunk_begin;  ///< first candidate of every chunk, then size()
  std::vector<std::size_t> share_begin;  ///< first slot of every chunk's group, then the count
  std::vector<index> share_target;       ///< particle b of every slot

  std::vector<std::uint8_t> active;  ///< in contact at the last step (carried with the state)
  /// What a cross pair hands to b. A slot out of contact holds exact zeros, which leave b's
  /// sums unchanged (a sum that starts from +0 or from the weight is never −0), so the sums do
  /// not depend on which candidates exist.
  struct share {
    vec<D> force = vec<D>::Zero();
    angular<D> torque = dimension<D>::zero_angular();
  };
  // Written by every step; zero where not active.
  std::vector<contact_force<D>> force;  ///< on b; a takes the opposite
  std::vector<share> shares;            ///< of the cross pairs, by slot

  std::size_t size() const { return a.size(); }
  bool cross(std::size_t e) const { return slot[e] >= 0; }

  void clear_topology() {
    a.clear();
    b.clear();
    image.clear();
    reduced_mass.clear();
  }

  /// Sizes the force slots after the topology (and `active`, carried by key) was rebuilt.
  void reset_step_arrays() {
    force.assign(size(), contact_force<D>{});
    shares.assign(share_target.size(), share{});
  }

  /// Chunks and the share slots of the cross pairs (see `slot`). `ids` (ascending, one per
  /// particle) is the particles' numbering in a larger scene of which the store holds a subset
  /// (a rank's share, mpi/distributed_dem.hpp); the chunks are then those of the larger scene
  /// that have particles here, so every pair is internal or cross as it is there. Empty: the
  /// particles' own indices.
  void index_by_chunk(std::size_t particles, std::size_t particles_per_chunk,
                      std::span<const index> ids = {}) {
    require(particles_per_chunk > 0, "particles per chunk must be positive, got ",
            particles_per_chunk);
    require(ids.empty() || ids.size() == particles, "index_by_chunk: ", ids.size(), " ids for ",
            particles, " particles");
    const std::size_t n = size();
    // chunk_of_[i]: the chunk of particle i, counting only the chunks that have particles.
    chunk_of_.resize(particles);
    std::size_t chunks = 0;
    for (std::size_t i = 0, key = 0; i < particles; ++i) {
      const std::size_t k =
          static_cast<std::size_t>(ids.empty() ? index(i) : ids[i]) / particles_per_chunk;
      require(ids.empty() || i == 0 || ids[i] > ids[i - 1],
              "index_by_chunk: particle ids must ascend, got ", ids.empty() ? 0 : ids[i], " after ",
              i == 0 || ids.empty() ? 0 : ids[i - 1]);
      if (i == 0 || k != key) ++chunks, key = k;
      chunk_of_[i] = chunks - 1;
    }
    chunks = std::max<std::size_t>(chunks, 1);
    chunk_begin.assign(1, 0);
    for (std::size_t i = 1, c = 1; i < particles; ++i)
      if (chunk_of_[i] == c) {
        chunk_begin.push_back(static_cast<std::size_t>(
            std::lower_bound(a.begin(), a.end(), static_cast<index>(i)) - a.begin()));
        ++c;
      }
    chunk_begin.push_back(n);
    const auto chunk_of = [this](index i) { return chunk_of_[static_cast<std::size_t>(i)]; };
    share_begin.assign(chunks + 1, 0);
    for (std::size_t k = 0; k < n; ++k)
      if (chunk_of(b[k]) != chunk_of(a[k])) ++share_begin[chunk_of(b[k]) + 1];
    for (std::size_t c = 1; c <= chunks; ++c) share_begin[c] += share_begin[c - 1];
    require(
        share_begin[chunks] <= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()),
        "too many pairs across thread chunks: ", share_begin[chunks]);
    share_target.resize(share_begin[chunks]);
    fill_.assign(share_begin.begin(), share_begin.end() - 1);
    slot.assign(n, -1);
    for (std::size_t e = 0; e < n; ++e) {
      if (chunk_of(b[e]) == chunk_of(a[e])) continue;
      const std::size_t s = fill_[chunk_of(b[e])]++;
      slot[e] = static_cast<std::int32_t>(s);
      share_target[s] = b[e];
    }
  }

 private:
  std::vector<std::size_t> fill_;
  std::vector<std::size_t> chunk_of_;
};

}  // namespace bpcm
