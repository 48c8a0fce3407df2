#pragma once
/// \file
/// The first contacts of the particles that replace a failed element (paper Eq. 30): bonded
/// with the element's strength (if the law bonds and the model asks for it), and, for the contacts
/// that cross the element's boundary, loaded with the element's stress by Eq. 30, F = A_c σ n,
/// so the released stress is not lost in one step.
///
/// The discrete Eq. 30: each boundary contact is assigned to the side of its element that it
/// crosses (the neighbour's facet that was that side, or else the side nearest its contact point),
/// and the areas A_c of the contacts on one side
/// are scaled so that they add up to the side's measure. The contacts then pass to the
/// neighbours exactly the force σ n |side| that the element's nodes passed before, and the
/// forces on the new particles add up to zero (Σ |side| n = 0 over a closed element): the
/// replacement neither kicks the neighbours nor the particles. Contacts between particles of
/// one cluster start stress-free (bonded or not): loading them with A_c σ n as well would give
/// every particle a net force of order A_c |σ|, as their normals do not close around it, and
/// throw the cluster apart.
///
/// Reach. Each side passes its force through the generated particles nearest to it: a side's
/// contacts are those within the side's reach, the gap of its nearest generated particle (0 when
/// one touches or overlaps it), or within the contact tolerance. The single inscribed particle
/// of the paper sits at the centroid and touches only the nearest side; the others are reached
/// across its gap to them, so Eq. 30 acts across every side that had a neighbour. The reach is
/// bounded like Eq. 2's tolerance: below the nearest particle's diameter and the element's
/// smallest altitude; a side farther away passes no preload (a free surface, released at once).
///
/// Energy. The preloaded springs store F_n²/2k_n + |F_t|²/2k_t. Where they are softer than the
/// element, the forces σ n |side| would store more than the element's strain energy V ½σ:C⁻¹:σ
/// and replacement would make energy; the element's tractions are then scaled by one factor so
/// that its contacts store exactly its strain energy (the side-by-side balance is kept, each side
/// passes the same fraction of σ n |side|).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/error.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"
#include "bpcm/couple/replacement.hpp"
#include "bpcm/detect/active_contact.hpp"
#include "bpcm/geometry/narrow_phase.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/law/traits.hpp"

namespace bpcm {

/// How the first contacts of generated particles are bonded.
enum class first_contact_bonds : std::uint8_t {
  none,            ///< not at all: they start as frictional contacts
  contact_table,   ///< with the contact table's T0 and C0 (the law's bonded_state(p))
  failed_element,  ///< with the failed element's tensile strength and cohesion
};

/// The contacts of generated particles found by one detection, in key order, with pointers to
/// their states, and the Eq. 30 initialisation of them.
template <int D, class Law>
struct generated_contacts {
  using state = typename Law::template state<D>;
  using stress_list = std::vector<std::pair<index, voigt>>;  ///< (particle, element stress), sorted

  std::vector<active_contact<D>> contacts;
  std::vector<state*> states;

  /// The element stress a generated particle carries, or null for any other particle.
  static const voigt* stress_of(const stress_list& stresses, index p) {
    const auto it = std::lower_bound(stresses.begin(), stresses.end(), p,
                                     [](const auto& s, index q) { return s.first < q; });
    return it != stresses.end() && it->first == p ? &it->second : nullptr;
  }
  static bool generated(const stress_list& stresses, index p) {
    return stress_of(stresses, p) != nullptr;
  }

  /// Spring energy F_n²/2k_n + |F_t|²/2k_t of a contact force t across the plane of normal n.
  template <class Stiffness>
  static double spring_energy(const vec<D>& t, const vec<D>& n, const Stiffness& k) {
    const double fn = t.dot(n);
    const double ft2 = (t - fn * n).squaredNorm();
    return 0.5 * fn * fn / k.normal + (k.tangential > 0.0 ? 0.5 * ft2 / k.tangential : 0.0);
  }

  /// The side (local facet, opposite that node) of an element that point p lies nearest to,
  /// measured outwards from its plane.
  static index crossed_side(const element_snapshot<D>& snap, const vec<D>& p) {
    index best = 0;
    double excess = -std::numeric_limits<double>::infinity();
    for (int f = 0; f <= D; ++f) {
      const auto [n, offset] = snap.facet_plane(f);
      if (n.dot(p) - offset > excess) excess = n.dot(p) - offset, best = f;
    }
    return best;
  }

  /// How far the contacts across each side of one replaced element reach (see the file comment).
  struct side_reach {
    index cell;                       ///< the replaced element
    std::array<double, D + 1> reach;  ///< with the margin for round-off
  };

  /// The reach of each side of every element whose particles `stresses` lists: the smallest gap
  /// from one of its particles (centres `x`, radii `r`) to the side, at least 0, and 0 where that
  /// exceeds the Eq. 2 bound (the particle's diameter, the element's smallest altitude). Sorted by
  /// element.
  template <class Snapshot>
  static std::vector<side_reach> reach_of_sides(const stress_list& stresses,
                                                std::span<const index> origin,
                                                std::span<const vec<D>> x,
                                                std::span<const double> r, Snapshot&& snapshot_of) {
    constexpr double far = std::numeric_limits<double>::max();
    std::vector<std::pair<index, index>> by_element;  // (element, particle)
    for (const auto& s : stresses) by_element.push_back({origin[s.first], s.first});
    std::sort(by_element.begin(), by_element.end());
    std::vector<side_reach> out;
    for (std::size_t i = 0; i < by_element.size();) {
      const index e = by_element[i].first;
      const element_snapshot<D> snap = snapshot_of(e);
      double altitude = far;
      for (int k = 0; k <= D; ++k) {
        const auto [n, offset] = snap.facet_plane(k);
        altitude = std::min(altitude, offset - n.dot(snap.x[k]));
      }
      side_reach s{e, {}};
      for (int k = 0; k <= D; ++k) {
        std::array<vec<D>, D> corners;
        for (int j = 0, c = 0; j <= D; ++j)
          if (j != k) corners[c++] = snap.x[j];
        double gap = far, diameter = 0.0;
        for (std::size_t j = i; j < by_element.size() && by_element[j].first == e; ++j) {
          const index p = by_element[j].second;
          const auto hit = particle_facet<D>(x[p], r[p], corners, far);
          if (hit && hit->gap < gap) gap = hit->gap, diameter = 2.0 * r[p];
        }
        // The margin for round-off: the narrow phase measures the gap on the neighbour's facet,
        // whose corners come in another order.
        const double margin = 1e-9 * altitude;
        s.reach[k] = (gap < std::min(diameter, altitude) ? std::max(gap, 0.0) : 0.0) + margin;
      }
      out.push_back(s);
      while (i < by_element.size() && by_element[i].first == e) ++i;
    }
    return out;
  }

  /// The widest reach, the tolerance of the detection that finds the first contacts.
  static double widest(const std::vector<side_reach>& reach, double tolerance) {
    double w = tolerance;
    for (const auto& s : reach)
      for (double d : s.reach) w = std::max(w, d);
    return w;
  }

  /// Bonds (when the law bonds, as `bonds` says) and preloads the contacts: `origin[p]` is the
  /// element particle p came from, `reach` the reach of each element's sides
  /// (reach_of_sides()), `tolerance` the contact tolerance of Eq. 2, `snapshot_of(e)` the
  /// element's geometry, `shared_side(e, c)` the side of element e that contact c's block facet
  /// was (−1 if none), `params_of(c)` and `kinematics(c)` a contact's parameters and kinematics
  /// (for its area and stiffness), `strain_energy(e)` the strain energy element e had (the most
  /// its preload may store), `strength_of(e)` its (tensile strength, cohesion) when it failed,
  /// and `book(e, energy)` receives the spring energy F²/2k put into the contacts of element e's
  /// particles. A contact neither touching (gap ≤ tolerance) nor within its side's reach is left
  /// alone: it was only found by the wider detection and is gone at the next one.
  template <class Snapshot, class SharedSide, class Params, class Kinematics, class StrainEnergy,
            class Strength, class Book>
  void initialise(const stress_list& stresses, std::span<const index> origin,
                  const std::vector<side_reach>& reach, double tolerance, first_contact_bonds bonds,
                  Snapshot&& snapshot_of, SharedSide&& shared_side, Params&& params_of,
                  Kinematics&& kinematics, StrainEnergy&& strain_energy, Strength&& strength_of,
                  Book&& book) {
    const auto stress_of = [&](index p) { return generated_contacts::stress_of(stresses, p); };
    const auto reach_of = [&](index e, index side) {
      const auto it = std::lower_bound(reach.begin(), reach.end(), e,
                                       [](const side_reach& s, index x) { return s.cell < x; });
      return it != reach.end() && it->cell == e ? it->reach[side] : 0.0;
    };
    // One record per (contact, generated side) that crosses the element's boundary.
    struct crossing {
      std::size_t contact;
      index side;  // (element, local side) as element · (D + 1) + side
      const voigt* stress;
      double area;
    };
    std::vector<crossing> crossings;
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const active_contact<D>& c = contacts[i];
      const bool pair = c.key.kind == contact_kind::particle_particle;
      const voigt* sa = stress_of(c.key.a);
      const voigt* sb = pair ? stress_of(c.key.b) : nullptr;
      const bool touching = -c.overlap <= tolerance;
      const bool internal = sa && sb && origin[c.key.a] == origin[c.key.b];
      const std::size_t first_record = crossings.size();
      if (!internal) {
        const double area = equivalent_area<D>(kinematics(c));
        for (const auto& [p, s] : {std::pair{c.key.a, sa}, std::pair{c.key.b, sb}}) {
          if (!s) continue;
          const index e = origin[p];
          const int shared = shared_side(e, c);
          const index side = shared >= 0 ? shared : crossed_side(snapshot_of(e), c.point);
          if (touching || -c.overlap <= reach_of(e, side))
            crossings.push_back({i, e * (D + 1) + side, s, area});
        }
      }
      if (!touching && crossings.size() == first_record) continue;
      if constexpr (contact_law_traits<Law, D>::bondable) {
        if (bonds == first_contact_bonds::contact_table) {
          *states[i] = Law::template bonded_state<D>(params_of(c));
        } else if (bonds == first_contact_bonds::failed_element) {
          // The weaker of the failed elements on either side (a particle from elsewhere or a
          // block facet adds none: the element's failure is what the contact inherits).
          double tensile = std::numeric_limits<double>::infinity(), cohesion = tensile;
          for (const auto& [p, s] : {std::pair{c.key.a, sa}, std::pair{c.key.b, sb}})
            if (s) {
              const auto [t, co] = strength_of(origin[p]);
              tensile = std::min(tensile, t), cohesion = std::min(cohesion, co);
            }
          if constexpr (contact_law_traits<Law, D>::takes_element_strength) {
            *states[i] = Law::template bonded_state<D>(params_of(c), tensile, cohesion);
          } else {
            fail(
                "model: bond_strength = failed_element needs a contact law with "
                "bonded_state(params, tensile, cohesion)");
          }
        }
      }
    }
    if constexpr (contact_law_traits<Law, D>::preloadable) {
      // Σ A_c per side, then each contact's share of its side's measure.
      std::vector<std::pair<index, double>> sum;
      for (const auto& x : crossings) sum.push_back({x.side, x.area});
      std::sort(sum.begin(), sum.end());
      std::vector<std::pair<index, double>> total;
      for (const auto& [side, a] : sum)
        if (!total.empty() && total.back().first == side)
          total.back().second += a;
        else
          total.push_back({side, a});
      auto total_of = [&](index side) {
        return std::lower_bound(total.begin(), total.end(), std::pair{side, -1.0})->second;
      };
      // Each record's traction −(A_c/ΣA_c) |side| σ n (the force on body 2 across the contact
      // plane of normal n, body 1 → body 2) and, per element, the spring energy its records
      // would store at full traction (a contact of n records counts 1/n of each).
      std::vector<vec<D>> traction_of(crossings.size());
      std::vector<std::pair<index, double>> energy_at_full;  // (element, energy)
      for (std::size_t r = 0; r < crossings.size();) {
        const std::size_t i = crossings[r].contact;
        const active_contact<D>& c = contacts[i];
        const auto k = Law::template stiffness<D>(params_of(c), kinematics(c));
        const std::size_t first_record = r;
        for (; r < crossings.size() && crossings[r].contact == i; ++r) {
          const crossing& x = crossings[r];
          const index e = x.side / (D + 1);
          const auto snap = snapshot_of(e);
          const int local = static_cast<int>(x.side % (D + 1));
          // The traction across the side: σ n_side, n_side oriented as the contact's normal. On
          // a contact with a block facet's interior the two normals agree; on one with a vertex
          // or an edge (a side reached where a nearer side ends, detect/particle_block.hpp) the
          // contact's normal is radial, and the side still passes σ n_side |side|.
          vec<D> n = c.normal;
          if (c.key.kind == contact_kind::particle_block) {
            n = snap.facet_plane(local).first;
            if (n.dot(c.normal) < 0.0) n = -n;
          }
          traction_of[r] =
              -x.area / total_of(x.side) * snap.facet_measure(local) * traction<D>(*x.stress, n);
        }
        for (std::size_t x = first_record; x < r; ++x)
          energy_at_full.push_back(
              {crossings[x].side / (D + 1),
               spring_energy(traction_of[x], c.normal, k) / static_cast<double>(r - first_record)});
      }
      // The preload may store no more than the element's strain energy: where the contact springs
      // are softer than the element, the same forces would store more energy than the element had
      // (replacement would create energy), and the element's tractions are scaled down by
      // √(U_e / E_e). Σ E over the contacts then stays below Σ U_e, also for a contact shared by
      // two elements (its energy is convex in the mean of its records' tractions).
      std::sort(energy_at_full.begin(), energy_at_full.end());
      std::vector<std::pair<index, double>> scale;  // (element, factor)
      for (const auto& [e, energy] : energy_at_full)
        if (!scale.empty() && scale.back().first == e)
          scale.back().second += energy;
        else
          scale.push_back({e, energy});
      for (auto& [e, energy] : scale) {
        const double limit = strain_energy(e);
        energy = energy > limit ? std::sqrt(std::max(limit, 0.0) / energy) : 1.0;
      }
      auto scale_of = [&](index e) {
        return std::lower_bound(scale.begin(), scale.end(), std::pair{e, -1.0})->second;
      };
      // A contact between particles of two elements replaced together takes the mean of the
      // two sides' tractions; records of one contact are adjacent.
      for (std::size_t r = 0; r < crossings.size();) {
        const std::size_t i = crossings[r].contact;
        const active_contact<D>& c = contacts[i];
        vec<D> t = vec<D>::Zero();
        int n = 0;
        const std::size_t first_record = r;
        for (; r < crossings.size() && crossings[r].contact == i; ++r, ++n)
          t += scale_of(crossings[r].side / (D + 1)) * traction_of[r];
        t /= n;
        const double fn = t.dot(c.normal);  // positive in compression
        Law::template preload<D>(*states[i], fn, (t - fn * c.normal).eval());
        const double energy =
            spring_energy(t, c.normal, Law::template stiffness<D>(params_of(c), kinematics(c)));
        for (std::size_t x = first_record; x < r; ++x)
          book(crossings[x].side / (D + 1), energy / n);
      }
    }
  }
};

}  // namespace bpcm
