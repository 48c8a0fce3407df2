#pragma once
/// \file
/// The vocabulary of the time-step report (core/time_step.hpp, docs/conventions.md "Time
/// step"): the classes that bound the explicit step and the entity that sets a limit. Here, below
/// block/ and solve/, so that both can name a limit.

#include <cmath>
#include <limits>

#include "bpcm/core/types.hpp"

namespace bpcm {

/// What limits the explicit step: the elements' own stable step, or a class of springs.
enum class step_class : int {
  block_elements = 0,       ///< element_stable_step of the live elements (block/)
  particle_contacts,        ///< particle–particle springs of the current contacts
  particle_block_contacts,  ///< particle–block springs, on the particle and on the block nodes
  block_springs,            ///< block–block semi-springs and semi-edges, on the block nodes
  forming_contacts,         ///< the contacts a free particle may form (a lower bound on its λ)
};
inline constexpr int step_class_count = 5;

inline const char* step_class_name(step_class c) {
  switch (c) {
    case step_class::block_elements:
      return "block elements";
    case step_class::particle_contacts:
      return "particle contacts";
    case step_class::particle_block_contacts:
      return "particle-block contacts";
    case step_class::block_springs:
      return "block-block springs";
    case step_class::forming_contacts:
      return "contacts that may form";
  }
  return "?";
}

/// The kind of entity a limit belongs to.
enum class step_entity : int { none = 0, element, particle, node };

inline const char* step_entity_name(step_entity e) {
  switch (e) {
    case step_entity::element:
      return "element";
    case step_entity::particle:
      return "particle";
    case step_entity::node:
      return "block node";
    case step_entity::none:
      break;
  }
  return "none";
}

/// The critical step of one class (or of the combined bound) and the entity that sets it.
struct step_limit {
  double critical = std::numeric_limits<double>::infinity();  ///< s, without a safety factor
  step_entity kind = step_entity::none;
  index entity = -1;  ///< element, particle or block-node index; -1 when nothing is loaded
  index body = -1;    ///< the body of an element or node; -1 for a particle

  bool bounded() const { return std::isfinite(critical); }
  /// Keeps the smaller of the two limits.
  void take_min(const step_limit& o) {
    if (o.critical < critical) *this = o;
  }
};

}  // namespace bpcm
