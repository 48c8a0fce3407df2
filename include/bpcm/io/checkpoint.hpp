#pragma once
/// \file
/// Checkpoint and restart of a whole `bpcm::model<Config>`: block nodes, elements with their law
/// state, bodies and materials, particles, the contact histories (shear force, bond strengths),
/// the stresses waiting to preload the contacts of freshly generated particles (Eq. 30), the
/// cached block topology (free facets and semi-springs, whose areas were measured when the
/// topology last changed), the RNG, the clock and the step size. Restoring and stepping on gives
/// bit for bit the run that never stopped.
///
/// File layout (native byte order; a checkpoint is for restarting on the same kind of machine):
///
///     offset  size  field
///          0     8  magic "BPCMCKPT"
///          8     4  format version (checkpoint_version)
///         12     4  dimension D
///         16     8  layout fingerprint of the Config's stored types
///         24     8  payload size n
///         32     n  payload: the run's extras, then the model's fields
///     32 + n     8  FNV-1a 64 checksum of bytes [0, 32 + n)
///
/// The payload is the fields of checkpoint_access::payload_fields in their order. Each
/// component (nodes, elements, bodies, particles, the model's own members) lists its fields once,
/// in one function that both the writer and the reader visit, so a member added to a component
/// is one line there. How a field is stored follows from its type (io/checkpoint_archive.hpp).
///
/// The extras (checkpoint_extras) come first: named byte records that the observers of a run
/// need to continue their outputs (frame times, lengths of the CSV histories, bonds seen intact)
/// and what a program needs to rebuild the scene the model lives in; the model itself does not
/// read them. They lead so that read_checkpoint_extras() can read them without a model, before a
/// program builds its scene.
///
/// A file that is too short, has another magic, version, dimension or configuration, a checksum
/// that does not match, or an inconsistent payload is rejected with a bpcm::error that names the
/// file and the byte offset (for a payload check, where the field it is about starts). The model
/// is read into a fresh one and moved in only once every check passed. Files are written to
/// `<name>.tmp` and renamed over `<name>`, so a crash in the middle of a write leaves the
/// previous checkpoint intact.
///
/// This is the file format; the observer that writes a checkpoint at a fixed interval during a
/// run is `checkpoint_every` (observe/checkpoint_every.hpp).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <utility>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

#include "bpcm/core/error.hpp"
#include "bpcm/io/checkpoint_archive.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/contact_table.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/solve/model.hpp"

namespace bpcm {

// 2: the extras section; 3: replacement records carry their preload energy; 7: the contact
// states of both laws carry their dashpot credit; 9: the extras lead the payload; 10: fields
// visited from one list per component (bodies as a vector, flags as checked bytes).
inline constexpr std::uint32_t checkpoint_version = 10;
inline constexpr std::size_t checkpoint_header_size = 32;

namespace detail {

inline constexpr char checkpoint_magic[8] = {'B', 'P', 'C', 'M', 'C', 'K', 'P', 'T'};

inline std::uint64_t fnv1a(std::span<const unsigned char> bytes,
                           std::uint64_t h = 14695981039346656037ull) {
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
void hash_in(std::uint64_t& h, const T& value) {
  h = fnv1a({reinterpret_cast<const unsigned char*>(&value), sizeof(T)}, h);
}

}  // namespace detail

/// Named records saved beside the model in a checkpoint: the cursors of a run's observers (how
/// many frames were written and when, how long each CSV history was, which bonds were ever
/// intact), so that a restarted run continues its outputs instead of starting them again. Values
/// are stored as the bytes of plain types; names are unique.
class checkpoint_extras {
 public:
  template <detail::checkpoint_plain T>
  void put(const std::string& name, const std::vector<T>& values) {
    std::vector<unsigned char> bytes(values.size() * sizeof(T));
    if (!values.empty())
      std::memcpy(bytes.data(), static_cast<const void*>(values.data()), bytes.size());
    for (auto& r : records_)
      if (r.first == name) {
        r.second = std::move(bytes);
        return;
      }
    records_.emplace_back(name, std::move(bytes));
  }
  template <detail::checkpoint_plain T>
  void put(const std::string& name, const T& value) {
    put(name, std::vector<T>{value});
  }
  void put(const std::string& name, const std::string& text) {
    put(name, std::vector<char>(text.begin(), text.end()));
  }

  bool has(const std::string& name) const { return find(name) != nullptr; }

  /// All values of a record; a missing record or one that is not a whole number of values is an
  /// error naming the source file.
  template <detail::checkpoint_plain T>
  std::vector<T> get_all(const std::string& name) const {
    const std::vector<unsigned char>* bytes = find(name);
    require(bytes != nullptr, source, ": the checkpoint has no record '", name,
            "' (written by another program?)");
    require(bytes->size() % sizeof(T) == 0, source, ": record '", name, "' holds ", bytes->size(),
            " bytes, not a whole number of ", sizeof(T), "-byte values");
    std::vector<T> values(bytes->size() / sizeof(T));
    if (!values.empty())
      std::memcpy(static_cast<void*>(values.data()), bytes->data(), bytes->size());
    return values;
  }
  /// The one value of a record.
  template <detail::checkpoint_plain T>
  T get(const std::string& name) const {
    const std::vector<T> values = get_all<T>(name);
    require(values.size() == 1, source, ": record '", name, "' holds ", values.size(),
            " values, expected 1");
    return values[0];
  }
  std::string get_text(const std::string& name) const {
    const std::vector<char> chars = get_all<char>(name);
    return std::string(chars.begin(), chars.end());
  }

  const auto& records() const { return records_; }
  void clear() { records_.clear(); }

  /// Names the checkpoint in errors (set by read_checkpoint / restore_checkpoint).
  std::string source = "checkpoint";

 private:
  friend struct checkpoint_access;
  const std::vector<unsigned char>* find(const std::string& name) const {
    for (const auto& r : records_)
      if (r.first == name) return &r.second;
    return nullptr;
  }
  std::vector<std::pair<std::string, std::vector<unsigned char>>> records_;
};

/// Saves and restores the members of a model (a friend of bpcm::model).
struct checkpoint_access {
  /// A hash of the sizes of the Config's stored types, so that a checkpoint of one configuration
  /// is not read into another.
  template <class M>
  static std::uint64_t fingerprint() {
    std::uint64_t h = 14695981039346656037ull;
    using E = typename M::element_type;
    using L = typename M::block_law_type;
    for (std::uint64_t v :
         {std::uint64_t(M::D), std::uint64_t(E::nodes), std::uint64_t(sizeof(typename L::state)),
          std::uint64_t(sizeof(typename L::params)), std::uint64_t(sizeof(typename M::state)),
          std::uint64_t(sizeof(typename M::params)),
          std::uint64_t(sizeof(typename M::generation_type::params)),
          std::uint64_t(sizeof(typename M::damping_type)), std::uint64_t(sizeof(index))})
      detail::hash_in(h, v);
    h = detail::fnv1a({reinterpret_cast<const unsigned char*>(E::name), std::strlen(E::name)}, h);
    return h;
  }

  // ---- the fields of each component, in file order, for the writer and the reader alike ----
  // (`S` is the component, const when written.) A member that carries state from step to step
  // is one line in the list of its component (docs/reliability.md).

  template <class A, class S>
  static void node_fields(A& a, S& n) {
    a("node positions", n.x), a("node reference positions", n.x0);
    a("node velocities", n.v), a("node forces", n.f), a("node masses", n.m);
    a("node fixity", n.fixed), a("prescribed node velocities", n.v_prescribed);
  }
  template <class A, class S>
  static void element_fields(A& a, S& e) {
    a("element connectivity", e.nodes), a("element stresses", e.stress);
    a("element law states", e.state), a("element alive flags", e.alive);
    a("element bodies", e.body), a("element volumes", e.volume0);
  }
  template <class A, class S>
  static void block_fields(A& a, S& b) {
    a("bodies", b.bodies);
    node_fields(a, b.nodes);
    element_fields(a, b.elements);
    a("block gravity", b.gravity), a("damping policy", b.damping), a("block time", b.time);
  }
  template <class A, class S>
  static void particle_fields(A& a, S& p) {
    a("particle centres", p.x), a("particle velocities", p.v), a("particle rotations", p.q);
    a("particle angular velocities", p.w), a("particle radii", p.r), a("particle masses", p.m);
    a("particle inertias", p.inertia), a("particle forces", p.f), a("particle torques", p.torque);
    a("particle materials", p.material), a("particle fixity", p.fixed);
  }
  /// The model's own members. The particle contact history lives in the particle phase, which
  /// hands it out as a view and takes it back through model::restored, so it is passed apart.
  template <class A, class M, class H>
  static void model_fields(A& a, M& m, H& particle_history) {
    block_fields(a, m.blocks);
    particle_fields(a, m.particles);
    a("particle start positions", m.particle_x0), a("particle origins", m.particle_origin);
    a("model settings", m.settings), a("generation parameters", m.generation_params);
    a("random engine state", m.rng), a("replacement records", m.replacements);
    a("time", m.time), a("step count", m.step_count), a("gravity", m.gravity_);
    a("time step", m.dt_), a("last step", m.last_step_), a("automatic step flag", m.auto_step_);
    a("node substeps", m.substeps_), a("last step's node substeps", m.last_substeps_);
    a("last node substep", m.last_node_step_);
    a("impulse window", m.window_.impulse), a("angular impulse window", m.window_.spin);
    a("next impulse window", m.next_window_.impulse);
    a("next angular impulse window", m.next_window_.spin);
    a("topology flag", m.topology_changed_);
    a("contact parameter table", m.phase_.table());
    a("body contact materials", m.body_material_), a("cell bodies", m.cell_body_);
    a("live incidence", m.live_incidence_);
    a("free facets", m.facets_), a("facet local numbers", m.facet_local_);
    a("semi-springs", m.semi_springs_.springs);
    a("particle contact history", particle_history);
    a("block contact history", m.semi_springs_.history);
    a("pending generated-contact stresses", m.pending_stress_);
  }
  /// The whole payload: the extras' records (name, bytes), then the model.
  template <class A, class X, class M, class H>
  static void payload_fields(A& a, X& extras, M& m, H& particle_history) {
    a("extras record", extras.records_);
    model_fields(a, m, particle_history);
  }

  template <class M>
  static void save(const M& m, const checkpoint_extras* extras, detail::checkpoint_writer& w) {
    const checkpoint_extras none;
    payload_fields(w, extras ? *extras : none, m, m.phase_.history());
  }

  /// Reads the extras alone (they lead the payload).
  static void load_extras(detail::checkpoint_reader& r, checkpoint_extras& extras) {
    r("extras record", extras.records_);
    check_extras(r, extras);
  }

  /// Reads the model (and its extras into `extras` if given) into a fresh model, checks it and
  /// only then moves it into `m`, so that a failed restore leaves `m` as it was.
  template <class M>
  static void load(M& m, detail::checkpoint_reader& r, checkpoint_extras* extras = nullptr) {
    checkpoint_extras read_extras;
    M fresh;
    contact_history<typename M::state> particle_history;
    payload_fields(r, read_extras, fresh, particle_history);
    if (!r.done()) r.error_at(r.position(), "payload has trailing bytes");
    check_extras(r, read_extras);
    check_model(r, fresh, particle_history);
    check_bodies(r, fresh.blocks);
    fresh.blocks.restored();
    fresh.restored(particle_history);
    m = std::move(fresh);
    if (extras) {
      extras->records_ = std::move(read_extras.records_);
      extras->source = r.source();
    }
  }

 private:
  static void check_extras(const detail::checkpoint_reader& r, const checkpoint_extras& x) {
    for (std::size_t i = 0; i < x.records_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        r.check(x.records_[i].first != x.records_[j].first, "extras record", "extras record '",
                x.records_[i].first, "' appears twice");
  }

  /// The checks that need several fields: equal lengths of the arrays of a store, indices in
  /// range, finite values where a step would spread a non-finite one.
  template <class M, class H>
  static void check_model(const detail::checkpoint_reader& r, const M& m,
                          const H& particle_history) {
    constexpr int D = M::D;
    const auto& nodes = m.blocks.nodes;
    const std::size_t nn = nodes.x.size();
    r.check(nodes.x0.size() == nn && nodes.v.size() == nn && nodes.f.size() == nn &&
                nodes.m.size() == nn && nodes.fixed.size() == nn && nodes.v_prescribed.size() == nn,
            "node positions", "node arrays of different lengths");
    for (std::size_t i = 0; i < nn; ++i)
      r.check(nodes.x[i].allFinite() && nodes.v[i].allFinite() && std::isfinite(nodes.m[i]),
              "node positions", "block node ", i, " has a non-finite position, velocity or mass");
    const auto& elements = m.blocks.elements;
    const std::size_t ne = elements.nodes.size();
    r.check(elements.stress.size() == ne && elements.state.size() == ne &&
                elements.alive.size() == ne && elements.body.size() == ne &&
                elements.volume0.size() == ne,
            "element connectivity", "element arrays of different lengths");
    for (std::size_t e = 0; e < ne; ++e)
      for (index id : elements.nodes[e])
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, "element connectivity", "element ", e,
                " refers to node ", id, " of ", nn);

    const auto& p = m.particles;
    const std::size_t np = p.x.size();
    for (std::size_t i = 0; i < np && i < p.r.size() && i < p.m.size(); ++i)
      r.check(p.x[i].allFinite() && std::isfinite(p.r[i]) && p.r[i] > 0.0 &&
                  std::isfinite(p.m[i]) && p.m[i] > 0.0,
              "particle centres", "particle ", i,
              " has a non-finite centre or a radius or mass that is not > 0");
    r.check(p.v.size() == np && p.q.size() == np && p.w.size() == np && p.r.size() == np &&
                p.m.size() == np && p.inertia.size() == np && p.f.size() == np &&
                p.torque.size() == np && p.material.size() == np && p.fixed.size() == np,
            "particle centres", "particle arrays of different lengths");
    r.check(m.particle_x0.size() == np && m.particle_origin.size() == np,
            "particle start positions", "particle start positions or origins do not match the ", np,
            " particles");

    const model_settings& s = m.settings;
    r.check(flag_byte(s.lock_rotation) && flag_byte(s.replacement) &&
                flag_byte(s.bond_new_contacts) && static_cast<std::uint8_t>(s.bond_strength) <= 1,
            "model settings", "a model setting flag is not 0 or 1");
    r.check(
        std::isfinite(m.dt_) && m.dt_ >= 0.0 && std::isfinite(m.last_step_) && m.last_step_ >= 0.0,
        "time step", "time step ", m.dt_, " or last step ", m.last_step_,
        " is not a finite value >= 0");

    r.check(s.node_substeps >= 0 && s.node_substeps <= max_node_substeps, "model settings",
            "node_substeps ", s.node_substeps, " is not in [0, ", max_node_substeps, "]");
    r.check(m.substeps_ >= 1 && m.substeps_ <= max_node_substeps && m.last_substeps_ >= 1 &&
                m.last_substeps_ <= max_node_substeps,
            "node substeps", "node substeps ", m.substeps_, " or ", m.last_substeps_,
            " is not in [1, ", max_node_substeps, "]");
    r.check(std::isfinite(m.last_node_step_) && m.last_node_step_ >= 0.0, "last node substep",
            "last node substep ", m.last_node_step_, " is not a finite value >= 0");
    for (const auto* w : {&m.window_, &m.next_window_})
      r.check(
          (w->impulse.empty() || w->impulse.size() == np) && w->spin.size() == w->impulse.size(),
          "impulse window", "an impulse window of ", w->impulse.size(), " entries for ", np,
          " particles");

    const std::size_t bodies = m.blocks.bodies.size(), facets = m.facets_.size();
    r.check(m.body_material_.size() == bodies && m.facet_local_.size() == facets,
            "body contact materials", "cached topology does not match the bodies");
    r.check(m.cell_body_.empty() || m.cell_body_.size() == ne, "cell bodies", "cell bodies for ",
            m.cell_body_.size(), " of ", ne, " elements");
    for (int b : m.cell_body_)
      r.check(b >= 0 && static_cast<std::size_t>(b) < bodies, "cell bodies", "cell of body ", b,
              " of ", bodies);
    for (int material : m.body_material_)
      r.check(material >= 0, "body contact materials", "body contact material ", material);
    for (int local : m.facet_local_)
      r.check(local >= 0 && local <= D, "facet local numbers", "facet local number ", local,
              " of a cell of ", D + 1, " nodes");
    for (const auto& f : m.facets_) {
      r.check(f.cell >= 0 && static_cast<std::size_t>(f.cell) < ne, "free facets", "facet of cell ",
              f.cell, " of ", ne);
      for (index id : f.nodes)
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, "free facets", "facet node ", id,
                " of ", nn);
    }
    for (const auto& spring : m.semi_springs_.springs)
      r.check(spring.facet >= 0 && static_cast<std::size_t>(spring.facet) < facets, "semi-springs",
              "semi-spring on facet ", spring.facet, " of ", facets);

    // The particle phase makes every pair of this history a candidate at its next rebuild.
    for (const contact_key& k : particle_history.keys()) {
      const bool pair = k.kind == contact_kind::particle_particle;
      r.check((pair || k.kind == contact_kind::particle_block) && k.a >= 0 &&
                  static_cast<std::size_t>(k.a) < np && k.b >= 0 &&
                  (pair ? k.a < k.b && static_cast<std::size_t>(k.b) < np
                        : static_cast<std::size_t>(k.b) < ne),
              "particle contact history", "particle contact (", k.a, ", ", k.b, ") for ", np,
              " particles and ", ne, " elements");
    }
    check_started<M>(r, particle_history, "particle contact history");
    check_started<M>(r, m.semi_springs_.history, "block contact history");
  }

  /// The bodies cover the node and element ranges in order, and each is a body that add_body
  /// accepts (its material, its elements at their reference positions): checked by adding it to
  /// a scratch block system, as the scene that wrote the checkpoint did.
  template <class B>
  static void check_bodies(const detail::checkpoint_reader& r, const B& blocks) {
    constexpr int D = B::D;
    const std::size_t nn = blocks.nodes.x.size(), ne = blocks.elements.nodes.size();
    index node_end = 0, element_end = 0;
    for (std::size_t i = 0; i < blocks.bodies.size(); ++i) {
      const auto& body = blocks.bodies[i];
      r.check(body.first_node == node_end && body.node_count > 0 &&
                  body.node_count <= index(nn) - node_end && body.first_element == element_end &&
                  body.element_count > 0 && body.element_count <= index(ne) - element_end,
              "bodies", "body ", i, " does not continue the node and element ranges");
      node_end += body.node_count;
      element_end += body.element_count;
      for (index e = body.first_element; e < element_end; ++e)
        r.check(blocks.elements.body[e] == index(i), "bodies", "element ", e, " is not in body ",
                i);
    }
    r.check(static_cast<std::size_t>(node_end) == nn && static_cast<std::size_t>(element_end) == ne,
            "bodies", "bodies cover ", node_end, " nodes and ", element_end,
            " elements, the stores hold ", nn, " and ", ne);
    B scratch(blocks.damping);
    for (std::size_t i = 0; i < blocks.bodies.size(); ++i) {
      const auto& body = blocks.bodies[i];
      simplex_mesh<D> mesh;
      for (index n = 0; n < body.node_count; ++n)
        mesh.nodes.push_back(blocks.nodes.x0[body.first_node + n]);
      for (index e = 0; e < body.element_count; ++e) {
        auto cell = blocks.elements.nodes[body.first_element + e];
        for (index& id : cell) {
          r.check(id >= body.first_node && id < body.first_node + body.node_count,
                  "element connectivity", "element ", body.first_element + e, " uses node ", id,
                  " outside its body ", i);
          id -= body.first_node;
        }
        mesh.cells.push_back(cell);
      }
      scratch.add_body(mesh, body.material);
    }
  }

  template <class M, class H>
  static void check_started(const detail::checkpoint_reader& r, const H& h, const char* what) {
    if constexpr (contact_law_traits<typename M::contact_law_type, M::D>::has_started_flag)
      for (index i = 0; i < h.size(); ++i)
        r.check(flag_byte(h.state(i).started), what, what, ": a contact state flag is not 0 or 1");
  }

  /// Whether the byte of a stored bool is 0 or 1 (looked at as a byte: loading a bool that
  /// holds another value is undefined).
  static bool flag_byte(const bool& b) {
    unsigned char byte = 0;
    std::memcpy(&byte, &b, 1);
    return byte <= 1;
  }
};

/// The checkpoint of `m` as bytes (header, payload, checksum), with the run's `extras` if any.
template <class Config>
std::vector<unsigned char> checkpoint_bytes(const model<Config>& m,
                                            const checkpoint_extras* extras = nullptr) {
  using M = model<Config>;
  detail::checkpoint_writer payload;
  checkpoint_access::save(m, extras, payload);
  detail::checkpoint_writer out;
  out("magic", detail::checkpoint_magic);
  out("format version", checkpoint_version);
  out("dimension", static_cast<std::uint32_t>(M::D));
  out("layout fingerprint", checkpoint_access::fingerprint<M>());
  out("payload size", static_cast<std::uint64_t>(payload.bytes.size()));
  out.bytes.insert(out.bytes.end(), payload.bytes.begin(), payload.bytes.end());
  out("checksum", detail::fnv1a(out.bytes));
  return std::move(out.bytes);
}

namespace detail {

/// What a checkpoint file is: its magic and the format version this build reads (a model's
/// checkpoint here, a DEM system's in io/dem_checkpoint.hpp).
struct checkpoint_format {
  const char* magic;  ///< 8 characters
  std::uint32_t version;
  const char* what;  ///< for errors: "a bpcm checkpoint"
};
inline constexpr checkpoint_format model_checkpoint_format{checkpoint_magic, checkpoint_version,
                                                           "a bpcm checkpoint"};

/// The first checks of checkpoint bytes: long enough for a header and a checksum, the magic, the
/// format version (each failure a bpcm::error naming `source` and the byte).
inline void check_header(std::span<const unsigned char> bytes, const std::string& source,
                         const checkpoint_format& format = model_checkpoint_format) {
  require(bytes.size() >= checkpoint_header_size + 8, source, ": byte ", bytes.size(),
          ": truncated: ", bytes.size(), " bytes, a checkpoint has at least ",
          checkpoint_header_size + 8);
  require(std::memcmp(bytes.data(), format.magic, 8) == 0, source, ": byte 0: not ", format.what,
          " (no ", std::string(format.magic, 8), " magic)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, sizeof version);
  require(version == format.version, source, ": byte 8: checkpoint format version ", version,
          ", this build reads version ", format.version);
}

/// The payload of checkpoint bytes after the checks that need no model: the header's, then the
/// payload size and the checksum.
inline std::span<const unsigned char> checked_payload(
    std::span<const unsigned char> bytes, const std::string& source,
    const checkpoint_format& format = model_checkpoint_format) {
  check_header(bytes, source, format);
  std::uint64_t size = 0;
  std::memcpy(&size, bytes.data() + 24, sizeof size);
  const std::size_t body = bytes.size() - checkpoint_header_size - 8;
  require(size <= body, source, ": byte ", bytes.size(), ": truncated: the payload has ", body,
          " of its ", size, " bytes");
  require(size == body, source, ": byte ", checkpoint_header_size + size + 8, ": ", body - size,
          " bytes after the end of the checkpoint");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + checkpoint_header_size + size, sizeof stored);
  const std::uint64_t computed = fnv1a(bytes.first(checkpoint_header_size + size));
  require(stored == computed, source, ": byte ", checkpoint_header_size + size,
          ": checksum mismatch (the file is corrupted)");
  return bytes.subspan(checkpoint_header_size, size);
}

inline std::vector<unsigned char> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  require(in.good(), "checkpoint ", path.string(), ": cannot open for reading");
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
}

}  // namespace detail

/// Restores `m` from checkpoint bytes; `source` names them in errors. `m` must have the same
/// Config as the model that wrote them; everything it held before is replaced. On error `m` is
/// left as it was. The extras section goes into `extras` if given.
template <class Config>
void restore_checkpoint(model<Config>& m, std::span<const unsigned char> bytes,
                        const std::string& source = "checkpoint",
                        checkpoint_extras* extras = nullptr) {
  using M = model<Config>;
  detail::check_header(bytes, source);
  std::uint32_t dim = 0;
  std::uint64_t fingerprint = 0;
  std::memcpy(&dim, bytes.data() + 12, sizeof dim);
  std::memcpy(&fingerprint, bytes.data() + 16, sizeof fingerprint);
  require(dim == static_cast<std::uint32_t>(M::D), source, ": byte 12: a ", dim,
          "D checkpoint cannot restore a ", M::D, "D model");
  require(fingerprint == checkpoint_access::fingerprint<M>(), source,
          ": byte 16: written by a model of another configuration (element, laws, generation or "
          "damping differ)");
  detail::checkpoint_reader reader(detail::checked_payload(bytes, source), source,
                                   checkpoint_header_size);
  checkpoint_access::load(m, reader, extras);
}

/// The extras of a checkpoint file alone, read without a model (they lead the payload): what a
/// program needs to know before it builds the scene that the checkpoint is restored into. The
/// file's size, magic, version and checksum are checked as by read_checkpoint; its dimension and
/// configuration are checked when the model is restored.
inline checkpoint_extras read_checkpoint_extras(const std::filesystem::path& path) {
  const std::vector<unsigned char> bytes = detail::read_file_bytes(path);
  detail::checkpoint_reader reader(detail::checked_payload(bytes, path.string()), path.string(),
                                   checkpoint_header_size);
  checkpoint_extras extras;
  checkpoint_access::load_extras(reader, extras);
  extras.source = path.string();
  return extras;
}

namespace detail {

/// Writes `bytes` into `<path>.tmp`, flushed to disk, then renamed over `path`, so that `path`
/// is always either the previous or the new complete file.
inline void write_file_atomically(const std::filesystem::path& path,
                                  const std::vector<unsigned char>& bytes) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  require(f != nullptr, "checkpoint ", path.string(), ": cannot open ", tmp.string(),
          " for writing");
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  ok = std::fflush(f) == 0 && ok;
#if __has_include(<unistd.h>)
  ok = ::fsync(::fileno(f)) == 0 && ok;
#endif
  ok = std::fclose(f) == 0 && ok;
  if (!ok) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail("checkpoint ", path.string(), ": writing ", bytes.size(), " bytes to ", tmp.string(),
         " failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  require(!ec, "checkpoint ", path.string(), ": rename from ", tmp.string(),
          " failed: ", ec.message());
}

}  // namespace detail

/// Writes the checkpoint atomically: into `<path>.tmp`, flushed to disk, then renamed over
/// `path`, so that `path` is always either the previous or the new complete checkpoint.
template <class Config>
void write_checkpoint(const model<Config>& m, const std::filesystem::path& path,
                      const checkpoint_extras* extras = nullptr) {
  detail::write_file_atomically(path, checkpoint_bytes(m, extras));
}

/// Reads a checkpoint file into `m` (see restore_checkpoint), its extras into `extras` if given.
template <class Config>
void read_checkpoint(model<Config>& m, const std::filesystem::path& path,
                     checkpoint_extras* extras = nullptr) {
  restore_checkpoint(m, detail::read_file_bytes(path), path.string(), extras);
}

}  // namespace bpcm
