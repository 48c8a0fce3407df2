#pragma once
/// \file
/// Strain-softening Mohr–Coulomb with tension cutoff (seed paper §3.1, Eqs. 12–14), a model of
/// `bpcm::block_law`. The return mapping follows docs/theory.md §1 (FLAC/FLAC3D formulation), which
/// gives one consistent reading of the signs that Eq. 12 mixes: tension positive, σ1 ≤ σ2 ≤ σ3,
///   f^s = σ1 − σ3 Nφ + 2c√Nφ   (shear failure when f^s < 0),
///   f^t = σt − σ3              (tension failure when f^t < 0),
/// so the uniaxial compressive strength is 2c√Nφ = 2c tan(45° + φ/2).
///
/// Per update: elastic trial (Eq. 11), principal stresses (principal_stress.hpp), shear or
/// tension return chosen by h (Eq. 12–13), apex correction, and where that is no plastic return
/// (edges of the pyramid, corners with the cutoff) the multi-surface return of docs/theory.md
/// §1.6; then the coaxial rotation back, hardening increments from the plastic principal strains
/// (§1.8), and linear softening of c and σt to zero at the ultimate plastic strains (Eq. 14). As
/// in FLAC, the softened properties act from the next update.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "bpcm/core/error.hpp"
#include "bpcm/law/elastic_moduli.hpp"
#include "bpcm/law/principal_stress.hpp"

namespace bpcm {

struct mohr_coulomb_softening {
  /// θ_p of Eq. 14, the plastic strain that softens the tensile strength. The paper calls it the
  /// bulk plastic strain; FLAC softens σt with the tensile plastic strain alone (docs/theory.md
  /// §1.8).
  enum class tension_softening : std::uint8_t {
    tensile_plastic_strain,  ///< Σ of the tension cutoff's multipliers (FLAC; the default)
    bulk_plastic_strain      ///< the plastic volume increase Δε1 + Δε2 + Δε3 of every return
  };

  /// The material as a user states it.
  struct properties {
    elastic_moduli elastic;
    double cohesion = 0.0;                  ///< c0 [Pa]
    double tension = 0.0;                   ///< σt0 [Pa] (capped at c0/tan φ)
    double friction_deg = 0.0;              ///< φ, in [0°, 90°)
    double dilation_deg = 0.0;              ///< ψ ≤ φ
    double ultimate_shear_strain = 0.01;    ///< ε_u^s: κs at which c reaches 0 (Eq. 14)
    double ultimate_tensile_strain = 1e-3;  ///< ε_u^t: κt at which σt reaches 0 (Eq. 14)
    /// What κt accumulates (Eq. 14's θ_p).
    tension_softening tension_measure = tension_softening::tensile_plastic_strain;
  };

  /// Validated properties with the derived constants of Eq. 13 and §1.6.
  struct params {
    properties input;
    double n_phi = 1.0, sqrt_n_phi = 1.0, n_psi = 1.0, tan_phi = 0.0;
    double a1 = 0.0, a2 = 0.0;  ///< α1 = K + 4G/3, α2 = K − 2G/3

    params() = default;
    explicit params(const properties& p) : input(p) {
      const elastic_moduli& e = p.elastic;
      require(std::isfinite(e.bulk) && e.bulk > 0.0 && std::isfinite(e.shear) && e.shear > 0.0,
              "mohr_coulomb_softening: elastic moduli must be > 0, got K = ", e.bulk,
              ", G = ", e.shear);
      require(std::isfinite(p.cohesion) && p.cohesion >= 0.0,
              "mohr_coulomb_softening: cohesion must be >= 0, got ", p.cohesion);
      require(std::isfinite(p.tension) && p.tension >= 0.0,
              "mohr_coulomb_softening: tensile strength must be >= 0, got ", p.tension);
      require(p.friction_deg >= 0.0 && p.friction_deg < 90.0,
              "mohr_coulomb_softening: friction angle must be in [0, 90) degrees, got ",
              p.friction_deg);
      require(p.dilation_deg > -90.0 && p.dilation_deg <= p.friction_deg,
              "mohr_coulomb_softening: dilation angle must be in (-90, friction angle = ",
              p.friction_deg, "] degrees, got ", p.dilation_deg);
      require(std::isfinite(p.ultimate_shear_strain) && p.ultimate_shear_strain > 0.0,
              "mohr_coulomb_softening: ultimate shear plastic strain must be > 0, got ",
              p.ultimate_shear_strain);
      require(std::isfinite(p.ultimate_tensile_strain) && p.ultimate_tensile_strain > 0.0,
              "mohr_coulomb_softening: ultimate tensile plastic strain must be > 0, got ",
              p.ultimate_tensile_strain);
      const double phi = p.friction_deg * std::numbers::pi / 180.0;
      const double psi = p.dilation_deg * std::numbers::pi / 180.0;
      n_phi = (1.0 + std::sin(phi)) / (1.0 - std::sin(phi));
      sqrt_n_phi = std::sqrt(n_phi);
      n_psi = (1.0 + std::sin(psi)) / (1.0 - std::sin(psi));
      tan_phi = std::tan(phi);
      a1 = e.alpha1();
      a2 = e.alpha2();
    }

    /// σt_max = c/tan φ, the apex of the shear cone (infinite for φ = 0).
    double apex(double c) const {
      return tan_phi > 0.0 ? c / tan_phi : std::numeric_limits<double>::infinity();
    }
    /// Cohesion after softening, Eq. 14: c0 (1 − min(1, κs/ε_u^s)).
    double softened_cohesion(double kappa_s) const {
      return input.cohesion * (1.0 - std::min(1.0, kappa_s / input.ultimate_shear_strain));
    }
    /// Tensile strength after softening, Eq. 14, capped at the apex of the current cone.
    double softened_tension(double kappa_t, double c) const {
      const double t =
          input.tension * (1.0 - std::min(1.0, kappa_t / input.ultimate_tensile_strain));
      return std::min(t, apex(c));
    }
  };

  /// Bits of state::flags, for output (FLAC's state indicator).
  enum flag : std::uint8_t { shear_now = 1, tension_now = 2, shear_past = 4, tension_past = 8 };

  struct state {
    double kappa_s = 0.0;  ///< shear hardening parameter (equivalent plastic shear strain)
    double kappa_t = 0.0;  ///< tensile hardening parameter θ_p (properties::tension_measure)
    double c = 0.0;        ///< current cohesion
    double t = 0.0;        ///< current tensile strength
    std::uint8_t flags = 0;
  };

  enum class mode : std::uint8_t { elastic, shear, tension };

  /// The outcome of one return in principal space.
  struct principal_result {
    mode kind = mode::elastic;
    bool apex = false;    ///< the apex correction was applied
    double lambda = 0.0;  ///< λs (shear) or λt (tension, single direction), §1.6
    std::array<double, 3> plastic_strain{};  ///< Δε1^p, Δε2^p, Δε3^p along the principal axes
    double d_kappa_s = 0.0;                  ///< shear hardening increment, §1.8
    double d_kappa_t = 0.0;                  ///< tensile hardening increment, §1.8
  };

  static state initial_state(const params& p) {
    state s;
    s.c = p.input.cohesion;
    s.t = std::min(p.input.tension, p.apex(s.c));
    return s;
  }

  /// Shear hardening increment from the plastic principal strains of a shear return (§1.8).
  static double shear_hardening_increment(double de1p, double de3p) {
    const double m = (de1p + de3p) / 3.0;
    return std::sqrt(0.5 * ((de1p - m) * (de1p - m) + m * m + (de3p - m) * (de3p - m)));
  }

  /// Stress correction of a trial stress given in principal values (σ1 ≤ σ2 ≤ σ3) for the
  /// strengths c and t; `sigma` is replaced by the corrected values (§1.5–1.6). FLAC's return
  /// (flac_return) where it lands on or inside every surface, which is everywhere but near the
  /// edges σ1 = σ2, σ2 = σ3 of the Mohr–Coulomb pyramid and the corners where it meets the
  /// tension cutoff; there the multi-surface return (corner_return).
  static principal_result return_principal(const params& p, double c, double t,
                                           std::array<double, 3>& sigma) {
    const std::array<double, 3> trial = sigma;
    principal_result r = flac_return(p, c, t, sigma);
    if (r.kind == mode::elastic) return r;
    // Taken where it is a return: the stress lands on or inside every surface, and the
    // correction is D times its plastic strain. FLAC's apex correction moves the stress with no
    // plastic strain that would take it there, and its two- and three-direction tension returns
    // split the plastic strain equally whatever the excess of each direction; the corner return
    // reaches the same stresses with the multipliers of each plane.
    const double tol = tolerance(c, t, trial);
    if (!r.apex && admissible(p, c, t, sigma, tol) &&
        consistent(p, trial, sigma, r.plastic_strain, tol))
      return r;
    // The planes FLAC's return used and those its stress violates are the likely active set
    // (the edge after a shear return that crossed σ2 over σ3, say): tried first.
    const auto planes = corner_planes(p, c, t);
    unsigned hint = 0;
    if (!r.apex) {
      if (r.kind == mode::shear) hint |= 1u;
      for (int k = 0; k < 3; ++k)
        if (r.kind == mode::tension && r.plastic_strain[k] > 0.0) hint |= 1u << (5 - k);
      for (int j = 0; j < 6; ++j) {
        const auto& pl = planes[j];
        if (pl.a[0] * sigma[0] + pl.a[1] * sigma[1] + pl.a[2] * sigma[2] + pl.b < -tol)
          hint |= 1u << j;
      }
    }
    sigma = trial;
    return corner_return(p, c, t, planes, sigma, hint);
  }

  /// Whether principal stresses (in any order) lie on or inside every surface: the shear
  /// criterion of the largest and smallest of them and the tension cutoff of the largest.
  static bool admissible(const params& p, double c, double t, std::array<double, 3> sigma,
                         double tol) {
    std::sort(sigma.begin(), sigma.end());
    return sigma[0] - sigma[2] * p.n_phi + 2.0 * c * p.sqrt_n_phi >= -tol && sigma[2] <= t + tol;
  }

 private:
  /// Whether σ_trial − σ = D Δε^p.
  static bool consistent(const params& p, const std::array<double, 3>& trial,
                         const std::array<double, 3>& sigma,
                         const std::array<double, 3>& plastic_strain, double tol) {
    const std::array<double, 3> d = elastic_times(p, plastic_strain);
    for (int i = 0; i < 3; ++i)
      if (std::abs(trial[i] - sigma[i] - d[i]) > tol) return false;
    return true;
  }

  /// Round-off scale of a return: 10⁻¹⁰ of the largest stress involved.
  static double tolerance(double c, double t, const std::array<double, 3>& sigma) {
    double scale = std::max(c, std::isfinite(t) ? std::abs(t) : 0.0);
    for (double v : sigma) scale = std::max(scale, std::abs(v));
    return 1e-10 * scale;
  }

  /// FLAC's return (§1.5–1.6): one surface chosen by the diagonal h through the corner of the
  /// shear and tension criteria, the tension cutoff extended to two or three directions.
  static principal_result flac_return(const params& p, double c, double t,
                                      std::array<double, 3>& sigma) {
    principal_result r;
    const double a1 = p.a1, a2 = p.a2, nf = p.n_phi, np = p.n_psi;
    const double fs = sigma[0] - sigma[2] * nf + 2.0 * c * p.sqrt_n_phi;
    const double ft = t - sigma[2];
    if (fs >= 0.0 && ft >= 0.0) return r;
    // Domain test with the diagonal h through the corner (σP, σt) of the two criteria (Eq. 12–13).
    const double sigma_p = t * nf - 2.0 * c * p.sqrt_n_phi;
    const double alpha_p = std::sqrt(1.0 + nf * nf) + nf;
    const double h = sigma[2] - t + alpha_p * (sigma[0] - sigma_p);
    if (h <= 0.0) {
      // Non-associated shear return with g^s = σ1 − σ3 Nψ.
      const double ra = a1 - a2 * np, rb = a2 - a1 * np;
      const double lambda = fs / (ra - rb * nf);
      sigma[0] -= lambda * ra;
      sigma[1] -= lambda * a2 * (1.0 - np);
      sigma[2] -= lambda * rb;
      r.kind = mode::shear;
      r.lambda = lambda;
      r.plastic_strain = {lambda, 0.0, -lambda * np};
      r.d_kappa_s = shear_hardening_increment(lambda, -lambda * np);
    } else {
      // Associated tension return (g^t = −σ3), extended to two or three failing directions as
      // in FLAC3D ≥ 7.
      const double f1 = sigma[0] - t, f2 = sigma[1] - t, f3 = sigma[2] - t;
      r.kind = mode::tension;
      if (f1 > 0.0) {
        const double e = (f1 + f2 + f3) / (a1 + 2.0 * a2);
        sigma = {t, t, t};
        r.plastic_strain = {e / 3.0, e / 3.0, e / 3.0};
        r.d_kappa_t = e;
      } else if (f2 > 0.0) {
        const double e = (f2 + f3) / (a1 + a2);
        sigma[0] -= (f2 + f3) * a2 / (a1 + a2);
        sigma[1] = t;
        sigma[2] = t;
        r.plastic_strain = {0.0, 0.5 * e, 0.5 * e};
        r.d_kappa_t = e;
      } else {
        r.lambda = -f3 / a1;
        sigma[0] -= f3 * a2 / a1;
        sigma[1] -= f3 * a2 / a1;
        sigma[2] = t;
        r.plastic_strain = {0.0, 0.0, f3 / a1};
        r.d_kappa_t = f3 / a1;
      }
    }
    // Apex correction: no principal stress may exceed the apex c/tan φ of the cone. The
    // volumetric plastic strain of moving there counts as tensile plastic strain.
    const double apex = p.apex(c);
    if (sigma[0] >= apex || sigma[1] >= apex || sigma[2] >= apex) {
      const double excess = (sigma[0] - apex) + (sigma[1] - apex) + (sigma[2] - apex);
      sigma = {apex, apex, apex};
      r.apex = true;
      r.kind = mode::tension;
      r.d_kappa_t += std::max(0.0, excess / (a1 + 2.0 * a2));
    }
    return r;
  }

  /// One plane f(σ) = a·σ + b ≥ 0 of the yield surface in the principal axes of the trial
  /// stress (labels 1, 2, 3 kept through the return), with the direction m of its plastic strain.
  struct yield_plane {
    std::array<double, 3> a;
    double b;
    std::array<double, 3> m;
    bool shear;
  };

  /// The planes a corner return may need: the shear criterion on (σ1, σ3) and its neighbours
  /// across the edges σ1 = σ2 (on (σ2, σ3)) and σ2 = σ3 (on (σ1, σ2)), non-associated with
  /// g = σi − Nψ σj, and the tension cutoff of each direction, associated.
  static std::array<yield_plane, 6> corner_planes(const params& p, double c, double t) {
    const double nf = p.n_phi, np = p.n_psi, k = 2.0 * c * p.sqrt_n_phi;
    return {{{{1.0, 0.0, -nf}, k, {-1.0, 0.0, np}, true},
             {{0.0, 1.0, -nf}, k, {0.0, -1.0, np}, true},
             {{1.0, -nf, 0.0}, k, {-1.0, np, 0.0}, true},
             {{0.0, 0.0, -1.0}, t, {0.0, 0.0, 1.0}, false},
             {{0.0, -1.0, 0.0}, t, {0.0, 1.0, 0.0}, false},
             {{-1.0, 0.0, 0.0}, t, {1.0, 0.0, 0.0}, false}}};
  }

  /// D·m in principal axes: α1 on the diagonal, α2 off it.
  static std::array<double, 3> elastic_times(const params& p, const std::array<double, 3>& m) {
    const double sum = m[0] + m[1] + m[2];
    std::array<double, 3> r;
    for (int i = 0; i < 3; ++i) r[i] = p.a2 * sum + (p.a1 - p.a2) * m[i];
    return r;
  }

  /// One candidate active set (bit j: plane j): its multipliers from H μ = −f(σ_trial),
  /// H_ij = −a_i·D m_j; taken (σ and r set, true) if every μ_j ≥ 0 and the stress is admissible.
  static bool try_active_set(const params& p, double c, double t,
                             const std::array<yield_plane, 6>& planes,
                             const std::array<std::array<double, 3>, 6>& dm,
                             const std::array<double, 3>& trial, unsigned set, double tol,
                             std::array<double, 3>& sigma, principal_result& r) {
    int active[3], n = 0;
    for (int j = 0; j < 6; ++j)
      if (set & (1u << j)) {
        if (!std::isfinite(planes[j].b)) return false;  // φ = 0 has no apex: σt = ∞ is no plane
        active[n++] = j;
      }
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const yield_plane& pi = planes[active[i]];
      rhs[i] = -(pi.a[0] * trial[0] + pi.a[1] * trial[1] + pi.a[2] * trial[2] + pi.b);
      for (int j = 0; j < n; ++j) {
        const auto& d = dm[active[j]];
        h(i, j) = -(pi.a[0] * d[0] + pi.a[1] * d[1] + pi.a[2] * d[2]);
      }
    }
    // Closed-form solve (the identity pads the unused rows): a singular H means parallel planes
    // or the apex of φ = 0.
    const double det = h.determinant();
    double scale = 1.0;
    for (int i = 0; i < n; ++i) scale *= h.row(i).norm();
    if (!(std::abs(det) > 1e-12 * scale)) return false;
    const Eigen::Vector3d mu = h.inverse() * rhs;
    for (int i = 0; i < n; ++i)
      if (mu[i] < -tol / p.a1) return false;
    std::array<double, 3> s = trial;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) s[k] -= mu[i] * dm[active[i]][k];
    if (!admissible(p, c, t, s, tol)) return false;
    sigma = s;
    r = corner_result(planes, active, n, mu);
    return true;
  }

  /// The multi-surface return of linear yield planes in principal stress space (Koiter's rule:
  /// Δσ = −Σ μ_j D m_j over the active planes, each active plane met exactly, μ_j ≥ 0), which
  /// for Mohr–Coulomb is the main-plane, edge and apex return of de Souza Neto, Perić & Owen
  /// (*Computational Methods for Plasticity*, Wiley 2008, §8.2) and which takes the tension
  /// cutoff in as Clausen, Damkilde & Andersen do for several yield planes (*Int. J. Numer.
  /// Methods Eng.* 66, 2006). The active set is searched from one plane to three, and the first
  /// one whose multipliers are non-negative and whose stress is admissible is taken
  /// (docs/theory.md §1.6).
  static principal_result corner_return(const params& p, double c, double t,
                                        const std::array<yield_plane, 6>& planes,
                                        std::array<double, 3>& sigma, unsigned hint) {
    std::array<std::array<double, 3>, 6> dm;
    for (int j = 0; j < 6; ++j) dm[j] = elastic_times(p, planes[j].m);
    const double tol = tolerance(c, t, sigma);
    const std::array<double, 3> trial = sigma;
    principal_result r;
    if (hint != 0 && std::popcount(hint) <= 3 &&
        try_active_set(p, c, t, planes, dm, trial, hint, tol, sigma, r))
      return r;
    for (int size = 1; size <= 3; ++size)
      for (unsigned set = 1; set < 64; ++set)
        if (std::popcount(set) == size && set != hint &&
            try_active_set(p, c, t, planes, dm, trial, set, tol, sigma, r))
          return r;
    // Unreachable for consistent strengths (t ≤ c/tan φ keeps the hydrostatic corner (t, t, t)
    // reachable by the three tension planes); kept as a safe state.
    r = principal_result{};
    const double corner = std::min(t, p.apex(c));
    const double excess = (trial[0] - corner) + (trial[1] - corner) + (trial[2] - corner);
    sigma = {corner, corner, corner};
    r.kind = mode::tension;
    r.apex = true;
    r.d_kappa_t = std::max(0.0, excess / (p.a1 + 2.0 * p.a2));
    r.plastic_strain = {r.d_kappa_t / 3.0, r.d_kappa_t / 3.0, r.d_kappa_t / 3.0};
    return r;
  }

  /// Plastic strain and hardening increments of an active set: Δε^p = Σ μ_j m_j; κs from the
  /// deviator of the shear planes' part, √(½ Σ (Δε_i − Δε_m)²) (FLAC's §1.8 formula, which it
  /// is when one plane is active), κt the sum of the tension multipliers.
  static principal_result corner_result(const std::array<yield_plane, 6>& planes, const int* active,
                                        int n, const Eigen::Vector3d& mu) {
    principal_result r;
    std::array<double, 3> shear{}, tension{};
    double mu_shear = 0.0, mu_tension = 0.0;
    int shear_planes = 0;
    for (int i = 0; i < n; ++i) {
      const yield_plane& pl = planes[active[i]];
      auto& part = pl.shear ? shear : tension;
      for (int k = 0; k < 3; ++k) part[k] += mu[i] * pl.m[k];
      (pl.shear ? mu_shear : mu_tension) += mu[i];
      shear_planes += pl.shear ? 1 : 0;
    }
    for (int k = 0; k < 3; ++k) r.plastic_strain[k] = shear[k] + tension[k];
    const double mean = (shear[0] + shear[1] + shear[2]) / 3.0;
    double dev = 0.0;
    for (double e : shear) dev += (e - mean) * (e - mean);
    r.d_kappa_s = std::sqrt(0.5 * dev);
    r.d_kappa_t = mu_tension;
    r.kind = n > shear_planes ? mode::tension : mode::shear;
    r.apex = shear_planes == 3;
    r.lambda = -(r.kind == mode::shear ? mu_shear : mu_tension);
    return r;
  }

 public:
  /// One update: σ ← return(σ + D:Δε), then softening of c and σt (used from the next update).
  static mode update(const params& p, state& s, voigt& stress, const voigt& strain_increment) {
    stress += p.input.elastic.stress_increment(strain_increment);
    s.flags &= static_cast<std::uint8_t>(~(shear_now | tension_now));
    principal_frame frame = principal_decompose(stress);
    std::array<double, 3> sigma = frame.sigma;
    const principal_result r = return_principal(p, s.c, s.t, sigma);
    if (r.kind == mode::elastic) return mode::elastic;
    stress = principal_compose(frame, sigma);
    if (r.d_kappa_s > 0.0) {
      s.kappa_s += r.d_kappa_s;
      s.c = p.softened_cohesion(s.kappa_s);
      s.flags |= shear_now | shear_past;
    }
    if (r.kind == mode::tension || r.d_kappa_t > 0.0) s.flags |= tension_now | tension_past;
    s.kappa_t += tension_softening_increment(p, r);
    // After any change of c, re-apply the cap σt ≤ c/tan φ (§1.8).
    s.t = p.softened_tension(s.kappa_t, s.c);
    return r.kind;
  }

  /// The increment of κt by one return: the tensile plastic strain, or the plastic volume
  /// increase Δε1^p + Δε2^p + Δε3^p (shear dilatancy included; a compacting return, ψ < 0,
  /// adds nothing, so σt never rises above σt0).
  static double tension_softening_increment(const params& p, const principal_result& r) {
    if (p.input.tension_measure == tension_softening::tensile_plastic_strain) return r.d_kappa_t;
    const auto& e = r.plastic_strain;
    return std::max(0.0, e[0] + e[1] + e[2]);
  }

  static double cohesion(const params&, const state& s) { return s.c; }
  static double tensile_strength(const params&, const state& s) { return s.t; }
  static double p_wave_modulus(const params& p) { return p.a1; }
  static double bulk_modulus(const params& p) { return p.input.elastic.bulk; }
  static const elastic_moduli& moduli(const params& p) { return p.input.elastic; }
  /// Equivalent plastic strains for output: (κs, κt).
  static double shear_plastic_strain(const state& s) { return s.kappa_s; }
  static double tensile_plastic_strain(const state& s) { return s.kappa_t; }
};

}  // namespace bpcm
