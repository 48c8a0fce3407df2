#pragma once
/// \file
/// Checkpoint and restart of a `bpcm::dem_system`: particles, prescribed block nodes and cells
/// with their reactions, the contact table, the contact states (bonds, shear springs), the
/// periodic box, the Verlet skin, the clock and the step size. Restoring and stepping on gives
/// the run that never stopped, bit for bit, with two limits that come from the Verlet rebuild a
/// restored system starts with (its candidates are found again): a periodic system wraps its
/// positions into the cell at that rebuild, a step that the uninterrupted run may not wrap at;
/// and a system that sorts its store (`sort_every` > 0) counts that rebuild towards its sorts.
/// Either one changes the round-off only. A checkpoint taken at a rebuild step has neither.
///
/// The file is laid out as a model's checkpoint (io/checkpoint.hpp: header, payload, FNV-1a
/// checksum, written to `<name>.tmp` and renamed), with its own magic "BPCMDEMC", so that a
/// model's checkpoint is not read as a DEM system's or the other way round. The broad phase is
/// not stored: the system a checkpoint is read into keeps its own (it changes the speed only).
/// mpi::distributed_dem writes the same file from any number of ranks and reads it on any number
/// (mpi/distributed_dem.hpp).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/io/checkpoint.hpp"
#include "bpcm/io/checkpoint_archive.hpp"
#include "bpcm/solve/dem_system.hpp"

namespace bpcm {

/// 1: the first format.
inline constexpr std::uint32_t dem_checkpoint_version = 1;

namespace detail {
inline constexpr char dem_checkpoint_magic[8] = {'B', 'P', 'C', 'M', 'D', 'E', 'M', 'C'};
inline constexpr checkpoint_format dem_checkpoint_format{
    dem_checkpoint_magic, dem_checkpoint_version, "a bpcm DEM system checkpoint"};
}  // namespace detail

/// Saves and restores the members of a dem_system (a friend of it).
struct dem_checkpoint_access {
  /// A hash of the sizes of the system's stored types, so that a checkpoint of one system type
  /// is not read into another.
  template <class S>
  static std::uint64_t fingerprint() {
    std::uint64_t h = 14695981039346656037ull;
    for (std::uint64_t v :
         {std::uint64_t(S::dim), std::uint64_t(sizeof(typename S::state)),
          std::uint64_t(sizeof(typename S::params)),
          std::uint64_t(sizeof(typename S::damping_type)), std::uint64_t(sizeof(index))})
      detail::hash_in(h, v);
    return h;
  }

  /// The fields in file order, for the writer and the reader alike (`S` const when written).
  template <class A, class S, class H>
  static void fields(A& a, S& s, H& history, double& skin) {
    checkpoint_access::particle_fields(a, s.particles);
    checkpoint_access::node_fields(a, s.block_nodes);
    a("block cells", s.cells_), a("block cell materials", s.cell_material_);
    a("block facets", s.facets_);
    a("gravity", s.gravity), a("damping policy", s.damping);
    a("rotation lock", s.lock_rotation), a("orientation flag", s.integrate_orientation);
    a("sort interval", s.sort_every), a("sorts", s.sorts_), a("particle ids", s.ids_);
    a("time", s.time), a("time step", s.dt_), a("last step", s.last_step_);
    a("contact tolerance", s.contact_tolerance), a("Verlet skin", skin);
    a("periodic box", s.box), a("particles per chunk", s.particles_per_chunk);
    a("contact parameter table", s.table());
    a("contact history", history);
  }

  template <class S>
  static std::vector<unsigned char> bytes(const S& s) {
    require(s.scene_ids.empty() && s.ghost.empty(),
            "checkpoint: the system is one rank's part of a decomposed scene; write the "
            "whole (mpi::distributed_dem::write_checkpoint)");
    detail::checkpoint_writer payload;
    double skin = s.skin.skin();
    fields(payload, s, s.history(), skin);
    detail::checkpoint_writer out;
    out("magic", detail::dem_checkpoint_magic);
    out("format version", dem_checkpoint_version);
    out("dimension", static_cast<std::uint32_t>(S::dim));
    out("layout fingerprint", fingerprint<S>());
    out("payload size", static_cast<std::uint64_t>(payload.bytes.size()));
    out.bytes.insert(out.bytes.end(), payload.bytes.begin(), payload.bytes.end());
    out("checksum", detail::fnv1a(out.bytes));
    return std::move(out.bytes);
  }

  /// Reads into a fresh system (with `s`'s broad phase), checks it, and only then moves it into
  /// `s`, so that a failed restore leaves `s` as it was.
  template <class S>
  static void restore(S& s, std::span<const unsigned char> bytes, const std::string& source) {
    constexpr int D = S::dim;
    detail::check_header(bytes, source, detail::dem_checkpoint_format);
    std::uint32_t dim = 0;
    std::uint64_t print = 0;
    std::memcpy(&dim, bytes.data() + 12, sizeof dim);
    std::memcpy(&print, bytes.data() + 16, sizeof print);
    require(dim == static_cast<std::uint32_t>(D), source, ": byte 12: a ", dim,
            "D checkpoint cannot restore a ", D, "D system");
    require(print == fingerprint<S>(), source,
            ": byte 16: written by a system of another type (contact law or damping differ)");
    detail::checkpoint_reader r(
        detail::checked_payload(bytes, source, detail::dem_checkpoint_format), source,
        checkpoint_header_size);
    S fresh(typename S::damping_type{}, s.broad);
    contact_history<typename S::state> history;
    double skin = 0.0;
    fields(r, fresh, history, skin);
    if (!r.done()) r.error_at(r.position(), "payload has trailing bytes");
    check(r, fresh, history, skin);
    fresh.skin = verlet_skin<D>(skin);
    fresh.restore(history);
    s = std::move(fresh);
  }

 private:
  /// The checks that need several fields: equal lengths, indices in range, finite values.
  template <class S, class H>
  static void check(const detail::checkpoint_reader& r, const S& s, const H& history, double skin) {
    constexpr int D = S::dim;
    const auto& p = s.particles;
    const std::size_t np = p.x.size();
    r.check(p.v.size() == np && p.q.size() == np && p.w.size() == np && p.r.size() == np &&
                p.m.size() == np && p.inertia.size() == np && p.f.size() == np &&
                p.torque.size() == np && p.material.size() == np && p.fixed.size() == np,
            "particle centres", "particle arrays of different lengths");
    for (std::size_t i = 0; i < np; ++i)
      r.check(p.x[i].allFinite() && p.v[i].allFinite() && std::isfinite(p.r[i]) && p.r[i] > 0.0 &&
                  std::isfinite(p.m[i]) && p.m[i] > 0.0 && p.material[i] >= 0,
              "particle centres", "particle ", i,
              " has a non-finite centre or velocity, a radius or mass that is not > 0, or a "
              "negative material");
    const auto& n = s.block_nodes;
    const std::size_t nn = n.x.size();
    r.check(n.x0.size() == nn && n.v.size() == nn && n.f.size() == nn && n.m.size() == nn &&
                n.fixed.size() == nn && n.v_prescribed.size() == nn,
            "node positions", "block node arrays of different lengths");
    for (std::size_t i = 0; i < nn; ++i)
      r.check(n.x[i].allFinite() && n.v[i].allFinite(), "node positions", "block node ", i,
              " has a non-finite position or velocity");
    const std::size_t nc = s.cells_.size();
    r.check(s.cell_material_.size() == nc, "block cell materials", s.cell_material_.size(),
            " materials for ", nc, " block cells");
    for (std::size_t c = 0; c < nc; ++c) {
      r.check(s.cell_material_[c] >= 0, "block cell materials", "block cell ", c, " has material ",
              s.cell_material_[c]);
      for (index id : s.cells_[c])
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, "block cells", "block cell ", c,
                " refers to node ", id, " of ", nn);
    }
    for (const auto& f : s.facets_) {
      r.check(f.cell >= 0 && static_cast<std::size_t>(f.cell) < nc, "block facets",
              "facet of cell ", f.cell, " of ", nc);
      for (index id : f.nodes)
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, "block facets", "facet node ", id,
                " of ", nn);
    }
    for (index id : s.ids_)
      r.check(id >= 0 && static_cast<std::size_t>(id) < np, "particle ids", "particle id ", id,
              " of ", np, " particles");
    r.check(std::isfinite(s.dt_) && s.dt_ >= 0.0 && std::isfinite(s.last_step_) &&
                s.last_step_ >= 0.0 && std::isfinite(s.time),
            "time", "time ", s.time, ", time step ", s.dt_, " or last step ", s.last_step_,
            " is not a finite value (the steps >= 0)");
    r.check(std::isfinite(s.contact_tolerance) && s.contact_tolerance >= 0.0 &&
                std::isfinite(skin) && skin >= 0.0,
            "contact tolerance", "contact tolerance ", s.contact_tolerance, " or Verlet skin ",
            skin, " is not a finite value >= 0");
    r.check(s.particles_per_chunk > 0 && s.sort_every >= 0, "sort interval", "sort interval ",
            s.sort_every, " or chunk size ", s.particles_per_chunk, " out of range");
    for (int k = 0; k < D; ++k)
      r.check(!s.box.periodic[k] || (std::isfinite(s.box.lo[k]) && std::isfinite(s.box.hi[k]) &&
                                     s.box.hi[k] > s.box.lo[k]),
              "periodic box", "periodic axis ", k, " spans [", s.box.lo[k], ", ", s.box.hi[k], ")");
    for (const contact_key& k : history.keys()) {
      const bool pair = k.kind == contact_kind::particle_particle;
      r.check((pair || k.kind == contact_kind::particle_block) && k.a >= 0 &&
                  static_cast<std::size_t>(k.a) < np && k.b >= 0 &&
                  (pair ? k.a < k.b && static_cast<std::size_t>(k.b) < np
                        : static_cast<std::size_t>(k.b) < nc),
              "contact history", "contact (", k.a, ", ", k.b, ") for ", np, " particles and ", nc,
              " block cells");
    }
  }
};

/// The checkpoint of `s` as bytes (header, payload, checksum).
template <int D, class Law, damping_policy Damping, class BroadPhase>
std::vector<unsigned char> checkpoint_bytes(const dem_system<D, Law, Damping, BroadPhase>& s) {
  return dem_checkpoint_access::bytes(s);
}

/// Restores `s` from checkpoint bytes; `source` names them in errors. On error `s` is left as
/// it was.
template <int D, class Law, damping_policy Damping, class BroadPhase>
void restore_checkpoint(dem_system<D, Law, Damping, BroadPhase>& s,
                        std::span<const unsigned char> bytes,
                        const std::string& source = "checkpoint") {
  dem_checkpoint_access::restore(s, bytes, source);
}

/// Writes the checkpoint of `s` atomically (see io/checkpoint.hpp).
template <int D, class Law, damping_policy Damping, class BroadPhase>
void write_checkpoint(const dem_system<D, Law, Damping, BroadPhase>& s,
                      const std::filesystem::path& path) {
  detail::write_file_atomically(path, checkpoint_bytes(s));
}

/// Reads a checkpoint file into `s` (see restore_checkpoint).
template <int D, class Law, damping_policy Damping, class BroadPhase>
void read_checkpoint(dem_system<D, Law, Damping, BroadPhase>& s,
                     const std::filesystem::path& path) {
  restore_checkpoint(s, detail::read_file_bytes(path), path.string());
}

}  // namespace bpcm
