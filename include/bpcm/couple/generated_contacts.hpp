#pragma once
/// \file
/// The first contacts of the particles that replace a failed element (paper Eq. 30): bonded
/// with the element's strength (if the law bonds and the model asks for it), and, for the contacts
/// that cross the element's boundary, loaded with the element's stress by Eq. 30, F = A_c σ n,
/// so the released stress is not lost in one step.
///
/// The discrete Eq. 30: each boundary contact is assigned to the side of its element that it
/// crosses (the side nearest its contact point), and the areas A_c of the contacts on one side
/// are scaled so that they add up to the side's measure. The contacts then pass to the
/// neighbours exactly the force σ n |side| that the element's nodes passed before, and the
/// forces on the new particles add up to zero (Σ |side| n = 0 over a closed element): the
/// replacement neither kicks the neighbours nor the particles. Contacts between particles of
/// one cluster start stress-free (bonded or not): loading them with A_c σ n as well would give
/// every particle a net force of order A_c |σ|, as their normals do not close around it, and
/// throw the cluster apart.
///
/// Energy. The preloaded springs store F_n²/2k_n + |F_t|²/2k_t. Where they are softer than the
/// element, the forces σ n |side| would store more than the element's strain energy V ½σ:C⁻¹:σ
/// and replacement would make energy; the element's tractions are then scaled by one factor so
/// that its contacts store exactly its strain energy (the side-by-side balance is kept, each side
/// passes the same fraction of σ n |side|).

#include <algorithm>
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
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/contact_stiffness.hpp"
#include "bpcm/solve/particle_phase.hpp"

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

  /// Bonds (when the law bonds, as `bonds` says) and preloads the contacts: `origin[p]` is the
  /// element particle p came from, `snapshot_of(e)` the element's geometry, `params_of(c)` and
  /// `kinematics(c)` a contact's parameters and kinematics (for its area and stiffness),
  /// `strain_energy(e)` the strain energy element e had (the most its preload may store),
  /// `strength_of(e)` its (tensile strength, cohesion) when it failed, and `book(e, energy)`
  /// receives the spring energy F²/2k put into the contacts of element e's particles.
  template <class Snapshot, class Params, class Kinematics, class StrainEnergy, class Strength,
            class Book>
  void initialise(const stress_list& stresses, std::span<const index> origin,
                  first_contact_bonds bonds, Snapshot&& snapshot_of, Params&& params_of,
                  Kinematics&& kinematics, StrainEnergy&& strain_energy, Strength&& strength_of,
                  Book&& book) {
    const auto stress_of = [&](index p) { return generated_contacts::stress_of(stresses, p); };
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
      if constexpr (bonding_contact_law<Law, D>) {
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
          if constexpr (requires { Law::template bonded_state<D>(params_of(c), 0.0, 0.0); }) {
            *states[i] = Law::template bonded_state<D>(params_of(c), tensile, cohesion);
          } else {
            fail(
                "model: bond_strength = failed_element needs a contact law with "
                "bonded_state(params, tensile, cohesion)");
          }
        }
      }
      const bool internal = sa && sb && origin[c.key.a] == origin[c.key.b];
      if (internal) continue;
      const double area = equivalent_area<D>(kinematics(c));
      for (const auto& [p, s] : {std::pair{c.key.a, sa}, std::pair{c.key.b, sb}}) {
        if (!s) continue;
        const index e = origin[p];
        crossings.push_back({i, e * (D + 1) + crossed_side(snapshot_of(e), c.point), s, area});
      }
    }
    if constexpr (requires(state s) { Law::template preload<D>(s, 0.0, vec<D>()); }) {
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
          const double side = snapshot_of(e).facet_measure(static_cast<int>(x.side % (D + 1)));
          traction_of[r] = -x.area / total_of(x.side) * side * traction<D>(*x.stress, c.normal);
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
