#pragma once
/// \file
/// The optional capabilities of a contact law and of a block law, each detected once, here.
///
/// A law must model its concept (`contact_law<L, D>`, `block_law<L>`, core/concepts.hpp); a
/// Config whose law does not is refused by check_config() with a `bpcm:` message. Everything
/// else a law may provide is optional: the library asks the traits below, never the law itself,
/// and a missing member takes the documented default. Where a default would make the physics
/// silently wrong (the energy budget without elastic moduli, a bond request to a law without
/// bonds), the use is refused with a `bpcm:` message instead. docs/customisation.md lists the
/// roles and their traits.
///
/// Each trait is a `static constexpr bool`, true where the law has the member named in its
/// comment; a user may specialise `contact_law_traits` / `block_law_traits` for a law whose
/// members are spelled differently, as long as the members the library calls exist.

#include <concepts>

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"
#include "bpcm/law/contact_batch.hpp"
#include "bpcm/law/contact_kinematics.hpp"
#include "bpcm/law/elastic_moduli.hpp"

namespace bpcm {

/// The optional capabilities of contact law L in dimension D.
template <class L, int D>
struct contact_law_traits {
  using params = typename L::params;
  using state = typename L::template state<D>;

  /// `bonded_state<D>(p)` and `intact<D>(s)` (bonding_contact_law): the law can bond two bodies.
  /// Enables model::bond, bond_to_block and bond_bodies, the bonded first contacts of generated
  /// particles (Eq. 30 with the element's strength) and the bond fields of the output.
  /// Default: no bonds; the bond calls are refused at compile time, generated particles start
  /// with frictional contacts, the batched pair kernel may be used.
  static constexpr bool bondable = bonding_contact_law<L, D>;

  /// `bonded_state<D>(p, tensile, cohesion)`: a bond with given strengths. Needed by
  /// model_settings::bond_strength = inherited_strength::failed_element. Default: that setting
  /// is refused when the model is configured (a run-time `model:` error).
  static constexpr bool takes_element_strength = requires(const params& p) {
    { L::template bonded_state<D>(p, 0.0, 0.0) } -> std::same_as<state>;
  };

  /// `preload<D>(s, fn, fs)`: starts a contact with a given elastic normal and shear force. Used
  /// for Eq. 30, the first contacts of generated particles inheriting the element's stress.
  /// Default: no preload; generated particles' first contacts start from their overlap alone
  /// (the element's stress is not handed on).
  static constexpr bool preloadable = requires(state & s) {
    L::template preload<D>(s, 0.0, vec<D>());
  };

  /// A `bool started` member of the state, false until the law's first evaluation. Checked by
  /// io/checkpoint.hpp when a state is read back. Default: nothing to check.
  static constexpr bool has_started_flag = requires(const state& s) {
    { s.started } -> std::convertible_to<bool>;
  };

  /// has_started_flag and preloadable: a fresh contact found deeper than a step's closing (after
  /// a replacement, couple/unloaded_start.hpp) starts from zero force. Default: such contacts
  /// load by their whole overlap at once.
  static constexpr bool starts_unloaded = has_started_flag && preloadable;

  /// `lanes<D, N>`, `load`, `store` and `force_lane` (batch_contact_law, law/contact_batch.hpp):
  /// a SIMD form for particle pairs. Default: the scalar `force` for every pair (same physics).
  static constexpr bool batched = batch_contact_law<L, D>;

  /// `rolls(p)`: whether contacts of `p` carry a rolling couple; the particle–block driver then
  /// fills contact_kinematics::rotation against the facet's rigid rotation. Default: rotation
  /// is the particles' relative spin only (no facet rotation fit), i.e. no rolling resistance
  /// on blocks.
  static constexpr bool rolls = requires(const params& p) {
    { L::rolls(p) } -> std::convertible_to<bool>;
  };

  /// `restitution_dashpot<D>(p, k)`: the law's own normal dashpot c_n, which the batched pair
  /// kernel adds to its lanes (the scalar force adds it itself). Default: none.
  static constexpr bool restitution_dashpot =
      requires(const params& p, const contact_kinematics<D>& k) {
    { L::template restitution_dashpot<D>(p, k) } -> std::convertible_to<double>;
  };

  /// A `double zeta` member of the params, the damping ratio of a restitution e < 1: where a
  /// pair's zeta > 0, the block–block contacts get their interface reduced masses, which the
  /// law's dashpot needs (couple/block_contacts.hpp). Default: those masses are computed only for
  /// a contact damping policy.
  static constexpr bool restitution_ratio = requires(const params& p) {
    { p.zeta } -> std::convertible_to<double>;
  };

  /// `mirror<D>(s)`: the state when its two bodies swap roles (vectors on body 2 change sign).
  /// Needed by spatial sorting (solve/spatial_sort.hpp). Default: sorting is refused (a run-time
  /// `particle_phase:` error).
  static constexpr bool mirrorable = requires(state & s) { L::template mirror<D>(s); };
};

/// The optional capabilities of block law L.
template <class L>
struct block_law_traits {
  using params = typename L::params;
  using state = typename L::state;

  /// `bulk_modulus(p)`: K, which sharpens the stable step bound (block/element_stable_step.hpp).
  /// Default: the bound D·M from p_wave_modulus(p) alone, safe for any law.
  static constexpr bool bulk_modulus = requires(const params& p) {
    { L::bulk_modulus(p) } -> std::convertible_to<double>;
  };

  /// `shear_plastic_strain(s)` and `tensile_plastic_strain(s)`: written as cell fields of the
  /// frames (observe/frames.hpp). Default: the fields are not written.
  static constexpr bool plastic_strain = requires(const state& s) {
    { L::shear_plastic_strain(s) } -> std::convertible_to<double>;
    { L::tensile_plastic_strain(s) } -> std::convertible_to<double>;
  };

  /// `moduli(p)`, a `const elastic_moduli&`: the elastic K and G that measure the strain energy
  /// ½ σ : C⁻¹ : σ. Needed by the energy budget (observe/energy_budget.hpp), which refuses a law
  /// without them at compile time; a replacement record then states an unbounded strain energy
  /// (model::replacement_record::strain_energy = ∞, the Eq. 30 preload is not capped by it).
  static constexpr bool elastic_moduli = requires(const params& p) {
    { L::moduli(p) } -> std::convertible_to<const bpcm::elastic_moduli&>;
  };
};

/// The elastic moduli of block law L (block_law_traits<L>::elastic_moduli).
template <class L>
const elastic_moduli& elastic_moduli_of(const typename L::params& p) {
  static_assert(block_law_traits<L>::elastic_moduli,
                "bpcm: the block law states no elastic moduli: give it "
                "`static const bpcm::elastic_moduli& moduli(const params&)` (the strain energy "
                "½ σ : C⁻¹ : σ needs K and G)");
  return L::moduli(p);
}

}  // namespace bpcm
