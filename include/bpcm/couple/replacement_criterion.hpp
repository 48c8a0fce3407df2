#pragma once
/// \file
/// When an element is replaced by particles: the replacement criterion, one policy of
/// `model<Config>` (`using criterion = ...;`, optional; concept `replacement_criterion`,
/// core/concepts.hpp).
///
/// After every step the model asks the criterion about each live element, in element order;
/// an element it declares failed is deleted and the generation strategy puts particles in its
/// place (couple/replacement.hpp). The criterion sees the element's block-law parameters and
/// state and its stress (`element_condition`), so that it may read the law's strengths, a
/// strain the law's state keeps, or a threshold of its own in the law's parameters. Like the
/// laws it is a stateless kernel: `C::failed(e)` is a static function, cheap (it runs for every
/// element and step) and deterministic.
///
/// The library's criterion is `strength_exhausted`, the paper's (§3.3): an element fails when
/// its cohesion or its tensile strength has softened to zero (Eq. 14).

#include "bpcm/core/concepts.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

/// What a replacement criterion sees of one live element of a block with law L.
template <class L>
struct element_condition {
  index element = no_index;        ///< the element's index in the block system
  const typename L::params& law;   ///< its body's block-law parameters
  const typename L::state& state;  ///< its law state (after the step's update)
  const voigt& stress;             ///< its Cauchy stress [xx, yy, zz, yz, zx, xy], tension > 0
  double volume0 = 0.0;            ///< its reference area (2D) or volume (3D)
};

/// The paper's criterion (§3.3, Eq. 14): the element fails once its cohesion or its tensile
/// strength is no longer positive (softened to zero; a NaN strength counts as failed). The
/// default of `model<Config>`.
struct strength_exhausted {
  template <block_law L>
  static bool failed(const element_condition<L>& e) {
    return !(L::cohesion(e.law, e.state) > 0.0 && L::tensile_strength(e.law, e.state) > 0.0);
  }
};

}  // namespace bpcm
