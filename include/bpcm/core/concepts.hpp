#pragma once
/// \file
/// The roles that `model<Config>` composes, as C++20 concepts. Each concept is the complete
/// contract of its role: a user type that satisfies it can replace the library's own policy.
/// `check_config<Config>()` (core/config.hpp) turns a failed concept into a `bpcm:` message.

#include <array>
#include <concepts>
#include <random>
#include <span>
#include <vector>

#include "bpcm/core/aabb.hpp"
#include "bpcm/core/dimension.hpp"
#include "bpcm/core/types.hpp"
#include "bpcm/core/voigt.hpp"

namespace bpcm {

/// A dimension trait: dimension<2> or dimension<3>, or a user type shaped like them.
template <class T>
concept dimension_traits = requires {
  { T::value } -> std::convertible_to<int>;
  typename T::vector;
  typename T::matrix;
  typename T::angular;
  typename T::rotation;
  { T::inertia_factor } -> std::convertible_to<double>;
}
&&(T::value == 2 || T::value == 3);

/// The members every element type declares: its dimension, its node count, its name (for error
/// messages) and the type of its node coordinates.
template <class E>
concept element_members = requires {
  { E::dim } -> std::convertible_to<int>;
  { E::nodes } -> std::convertible_to<int>;
  { E::name } -> std::convertible_to<const char*>;
  typename E::coordinates;
};

/// A straight-sided simplex: dim 2 or 3 and nodes == dim + 1 (tri3, tet4). The library's
/// facets, block contacts, replacement snapshot (element_snapshot's D + 1 nodes) and Eq. 29
/// velocity field are written for linear simplices; another shape is refused.
template <class E>
concept simplex_element = element_members<E> &&(E::dim == 2 || E::dim == 3) &&
                          (E::nodes == E::dim + 1);

/// A finite element over straight-sided simplices: a simplex_element whose `coordinates` are
/// `std::array<vec<dim>, nodes>`, with its measure `signed_measure(x)` (signed area/volume from
/// node coordinates; positive when correctly oriented) and the gradients of its shape functions
/// `shape_gradients(x)` (a dim × nodes matrix, one column per node, constant over the element).
/// Everything else an element needs (velocity gradient, internal forces, lumped mass, smallest
/// altitude, stable step) is written once from these in block/element_kinematics.hpp and
/// block/element_stable_step.hpp.
template <class E>
concept element = simplex_element<E> &&
    std::same_as<typename E::coordinates, std::array<vec<E::dim>, E::nodes>> &&
    requires(const typename E::coordinates& x) {
  { E::signed_measure(x) } -> std::convertible_to<double>;
  { E::shape_gradients(x) } -> std::convertible_to<Eigen::Matrix<double, E::dim, E::nodes>>;
};

/// A block constitutive law as a stateless kernel: run-time parameters, per-element state, and
/// an update that maps the old stress and a strain increment (Voigt-6, tension positive) to the
/// new stress. It reports the current cohesion and tensile strength, which drive replacement,
/// the state of a fresh element, and its P-wave modulus K + 4G/3 for the time step (with an
/// optional `bulk_modulus(p)`, which sharpens the step bound: block/element_stable_step.hpp).
template <class L>
concept block_law = requires {
  typename L::params;
  typename L::state;
}
&&requires(const typename L::params& p, typename L::state& s, voigt& stress, const voigt& de) {
  {L::update(p, s, stress, de)};
  { L::cohesion(p, s) } -> std::convertible_to<double>;
  { L::tensile_strength(p, s) } -> std::convertible_to<double>;
  { L::initial_state(p) } -> std::convertible_to<typename L::state>;
  { L::p_wave_modulus(p) } -> std::convertible_to<double>;
};

/// Candidate pairs produced by a broad phase (defined in detect/candidates.hpp).
template <int D>
struct candidate_pairs;

/// A broad phase for dimension D: `b.find(centres, radii, facet_boxes, margin, out)` fills `out`
/// with every particle pair whose boxes centre ± (r + margin) overlap (i < j) and every
/// (particle, facet) pair whose particle box overlaps the facet box, both sorted and without
/// duplicates, so that any two broad phases give identical candidates (detect/candidates.hpp).
/// `find` may keep buffers between calls (it is non-const) but must not depend on earlier calls.
template <class B, int D>
concept broad_phase = requires(B& b, std::span<const vec<D>> centres, std::span<const double> radii,
                               std::span<const aabb<D>> facet_boxes, double margin,
                               candidate_pairs<D>& out) {
  {b.find(centres, radii, facet_boxes, margin, out)};
};

/// Damping applied to the unbalanced force of one degree of freedom: (force, velocity) → force.
template <class P>
concept damping_policy = requires(const P& p, double force, double velocity) {
  { p.damp(force, velocity) } -> std::convertible_to<double>;
};

/// A damping policy that also puts a viscous dashpot on every contact's normal direction:
/// `p.normal_dashpot(kn, reduced_mass, dt)` is the dashpot coefficient c_n (N·s/m) for a
/// contact of normal stiffness kn integrated with time step dt. (A restitution per material
/// pair is a contact property instead, `contact_material::restitution`, and works with any
/// damping policy.)
template <class P>
concept contact_damping_policy = damping_policy<P> &&
    requires(const P& p, double stiffness, double reduced_mass, double dt) {
  { p.normal_dashpot(stiffness, reduced_mass, dt) } -> std::convertible_to<double>;
};

/// Contact vocabulary (defined in law/contact_kinematics.hpp).
template <int D>
struct contact_kinematics;
template <int D>
struct contact_force;
struct contact_stiffness;

/// A contact law for dimension D as a stateless kernel: run-time `params` (one set per pair of
/// materials), a per-contact `state<D>` kept in the contact history (value-initialised for a new
/// contact), its stiffness for the time step and dashpots, and the force of one step, which
/// updates the state (law/brittle_mohr_coulomb.hpp, law/linear_spring_dashpot.hpp).
template <class L, int D>
concept contact_law = requires {
  typename L::params;
  typename L::template state<D>;
}
&&requires(const typename L::params& p, typename L::template state<D>& s,
           const contact_kinematics<D>& k) {
  { L::template stiffness<D>(p, k) } -> std::same_as<contact_stiffness>;
  { L::template force<D>(p, s, k) } -> std::same_as<contact_force<D>>;
};

/// A contact law that can bond two particles: `bonded_state<D>(p)` is the state of a fresh bond
/// (initial T, C from p) and `intact(s)` says whether it still holds.
template <class L, int D>
concept bonding_contact_law = contact_law<L, D> &&
    requires(const typename L::params& p, const typename L::template state<D>& s) {
  { L::template bonded_state<D>(p) } -> std::same_as<typename L::template state<D>>;
  { L::template intact<D>(s) } -> std::convertible_to<bool>;
};

/// What a generation strategy sees of a failed element and what it produces
/// (couple/replacement.hpp).
template <int D>
struct element_snapshot;
template <int D>
struct spawned_particle;

/// What a replacement criterion sees of one element (couple/replacement_criterion.hpp).
template <class L>
struct element_condition;

/// A replacement criterion for block law L: `C::failed(e)` says whether the live element `e`
/// (its block-law parameters, law state and stress, an element_condition<L>) has failed and is
/// to be replaced by particles now. Static and stateless, like the laws; the library's is
/// `strength_exhausted` (cohesion or tensile strength at zero, Eq. 14).
template <class C, class L>
concept replacement_criterion = requires(const element_condition<L>& e) {
  { C::failed(e) } -> std::convertible_to<bool>;
};

/// A generation strategy: run-time `params` and `generate(p, element, rng, out)`, which appends
/// the particles that replace one failed element (single_particle, random_cluster).
template <class G, int D>
concept generation_strategy = requires {
  typename G::params;
}
&&requires(const typename G::params& p, const element_snapshot<D>& e, std::mt19937_64& rng,
           std::vector<spawned_particle<D>>& out) {
  {G::generate(p, e, rng, out)};
};

}  // namespace bpcm
