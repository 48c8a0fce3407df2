#pragma once
/// \file
/// Compile-time checks of a model configuration: one struct names one policy per role
/// (docs/architecture.md). A configuration that misses a role or names a type that does not model
/// it fails here with a message that starts with "bpcm:" and says what is missing, instead of a
/// deep template error inside the step loop.

#include "bpcm/core/concepts.hpp"

namespace bpcm {

template <class C>
consteval bool check_config() {
  static_assert(
      requires { C::dim; }, "bpcm: the Config must declare `static constexpr int dim`");
  if constexpr (requires { C::dim; }) {
    static_assert(C::dim == 2 || C::dim == 3, "bpcm: Config::dim must be 2 or 3");
  }
  static_assert(
      requires { typename C::element; },
      "bpcm: the Config must name its element, e.g. `using element = bpcm::tri3;`");
  if constexpr (requires { typename C::element; }) {
    using E = typename C::element;
    static_assert(element_members<E>,
                  "bpcm: Config::element does not model bpcm::element (it needs dim, nodes, name, "
                  "coordinates, signed_measure(x) and shape_gradients(x))");
    if constexpr (element_members<E>) {
      static_assert(simplex_element<E>,
                    "bpcm: Config::element must be a straight-sided simplex (dim 2 or 3, nodes == "
                    "dim + 1): facets, block contacts and replacement assume one");
      if constexpr (simplex_element<E>) {
        static_assert(element<E>,
                      "bpcm: Config::element does not model bpcm::element (it needs coordinates = "
                      "std::array<vec<dim>, nodes>, signed_measure(x) and shape_gradients(x) "
                      "as a dim x nodes matrix)");
      }
    }
    if constexpr (element<typename C::element> && requires { C::dim; }) {
      static_assert(C::element::dim == C::dim,
                    "bpcm: Config::element is for another dimension than Config::dim");
    }
  }
  static_assert(
      requires { typename C::block_law; },
      "bpcm: the Config must name its block law, e.g. "
      "`using block_law = bpcm::mohr_coulomb_softening;`");
  if constexpr (requires { typename C::block_law; }) {
    static_assert(block_law<typename C::block_law>,
                  "bpcm: Config::block_law does not model bpcm::block_law (it needs params, "
                  "state, update(p, s, stress, strain_increment), cohesion(p, s), "
                  "tensile_strength(p, s), initial_state(p) and p_wave_modulus(p))");
  }
  static_assert(
      requires { typename C::contact_law; },
      "bpcm: the Config must name its contact law, e.g. "
      "`using contact_law = bpcm::brittle_mohr_coulomb;`");
  if constexpr (
      requires { typename C::contact_law; } && requires { C::dim; }) {
    if constexpr (C::dim == 2 || C::dim == 3) {
      static_assert(contact_law<typename C::contact_law, C::dim>,
                    "bpcm: Config::contact_law does not model bpcm::contact_law (it needs params, "
                    "state<D>, stiffness<D>(p, kinematics) and force<D>(p, state, kinematics))");
    }
  }
  static_assert(
      requires { typename C::generation; },
      "bpcm: the Config must name its generation strategy, e.g. "
      "`using generation = bpcm::single_particle;`");
  if constexpr (
      requires { typename C::generation; } && requires { C::dim; }) {
    if constexpr (C::dim == 2 || C::dim == 3) {
      static_assert(generation_strategy<typename C::generation, C::dim>,
                    "bpcm: Config::generation does not model bpcm::generation_strategy (it needs "
                    "params and generate(p, element_snapshot, rng, out))");
    }
  }
  if constexpr (
      requires { typename C::criterion; } && requires { typename C::block_law; }) {
    static_assert(replacement_criterion<typename C::criterion, typename C::block_law>,
                  "bpcm: Config::criterion does not model bpcm::replacement_criterion for "
                  "Config::block_law (it needs a static `bool failed(const "
                  "bpcm::element_condition<block_law>&)`)");
  }
  return true;
}

}  // namespace bpcm
