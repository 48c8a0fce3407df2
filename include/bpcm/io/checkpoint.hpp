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
///         32     n  payload: the run's extras, then the model's fields (checkpoint_access)
///     32 + n     8  FNV-1a 64 checksum of bytes [0, 32 + n)
///
/// The payload starts with the run's extras (checkpoint_extras): named byte records that the
/// observers of a run need to continue their outputs (frame times, lengths of the CSV histories,
/// bonds seen intact) and what a program needs to rebuild the scene the model lives in; the model
/// itself does not read them. They come first so that read_checkpoint_extras() can read them
/// without a model, before a program builds its scene.
///
/// A file that is too short, has another magic, version, dimension or configuration, a checksum
/// that does not match, or an inconsistent payload is rejected with a bpcm::error that names the
/// file and the byte offset. Files are written to `<name>.tmp` and renamed over `<name>`, so a
/// crash in the middle of a write leaves the previous checkpoint intact.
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
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

#include "bpcm/core/error.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/solve/model.hpp"

namespace bpcm {

// 2: the extras section; 3: replacement records carry their preload energy; 7: the contact
// states of both laws carry their dashpot credit; 9: the extras lead the payload.
inline constexpr std::uint32_t checkpoint_version = 9;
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

/// Types stored as their bytes: plain aggregates of numbers and fixed-size Eigen objects (which
/// own no memory, so their bytes are their value).
template <class T>
concept checkpoint_plain = std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;

class checkpoint_writer {
 public:
  template <checkpoint_plain T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const unsigned char*>(static_cast<const void*>(&value));
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <checkpoint_plain T>
  void put(const std::vector<T>& values) {
    put(static_cast<std::uint64_t>(values.size()));
    if (values.empty()) return;
    const auto* p = reinterpret_cast<const unsigned char*>(static_cast<const void*>(values.data()));
    bytes.insert(bytes.end(), p, p + values.size() * sizeof(T));
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  std::vector<unsigned char> bytes;
};

class checkpoint_reader {
 public:
  checkpoint_reader(std::span<const unsigned char> payload, std::string source, std::size_t base)
      : data_(payload), source_(std::move(source)), base_(base) {}

  template <checkpoint_plain T>
  void get(T& value, const char* what) {
    need(sizeof(T), what);
    std::memcpy(static_cast<void*>(&value), data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  template <checkpoint_plain T>
  void get(std::vector<T>& values, const char* what) {
    const std::size_t at = pos_;
    std::uint64_t count = 0;
    get(count, what);
    // The count is bounded by the bytes left, so a corrupted count cannot ask for huge memory.
    if (sizeof(T) > 0 && count > (data_.size() - pos_) / sizeof(T))
      error_at(at, what, ": ", count, " entries of ", sizeof(T), " bytes declared, only ",
               data_.size() - pos_, " bytes left");
    values.resize(static_cast<std::size_t>(count));
    if (count > 0)  // an empty vector's data() may be null, which memcpy must not get
      std::memcpy(static_cast<void*>(values.data()), data_.data() + pos_,
                  values.size() * sizeof(T));
    pos_ += values.size() * sizeof(T);
  }
  void get(std::string& s, const char* what) {
    std::vector<char> chars;
    get(chars, what);
    s.assign(chars.begin(), chars.end());
  }

  /// Checks a condition on data just read (at byte `at`).
  template <class... Parts>
  void check(bool condition, std::size_t at, Parts&&... parts) const {
    if (!condition) error_at(at, std::forward<Parts>(parts)...);
  }
  template <class... Parts>
  [[noreturn]] void error_at(std::size_t at, Parts&&... parts) const {
    fail(source_, ": byte ", base_ + at, ": ", std::forward<Parts>(parts)...);
  }
  std::size_t position() const { return pos_; }
  const std::string& source() const { return source_; }
  bool done() const { return pos_ == data_.size(); }

 private:
  void need(std::size_t n, const char* what) const {
    if (data_.size() - pos_ < n)
      error_at(pos_, "truncated payload: ", what, " needs ", n, " bytes, ", data_.size() - pos_,
               " left");
  }
  std::span<const unsigned char> data_;
  std::string source_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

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

  static void save_extras(const checkpoint_extras* extras, detail::checkpoint_writer& w) {
    const std::size_t count = extras ? extras->records_.size() : 0;
    w.put(static_cast<std::uint64_t>(count));
    for (std::size_t i = 0; i < count; ++i) {
      w.put(extras->records_[i].first);
      w.put(extras->records_[i].second);
    }
  }

  /// Reads the extras section; into `extras` if given (skipped otherwise, still checked).
  static void load_extras(detail::checkpoint_reader& r, checkpoint_extras* extras) {
    const std::size_t at = r.position();
    std::uint64_t count = 0;
    r.get(count, "extras record count");
    checkpoint_extras read;
    for (std::uint64_t i = 0; i < count; ++i) {
      std::string name;
      std::vector<unsigned char> bytes;
      r.get(name, "extras record name"), r.get(bytes, "extras record");
      r.check(!read.has(name), at, "extras record '", name, "' appears twice");
      read.records_.emplace_back(std::move(name), std::move(bytes));
    }
    if (extras) extras->records_ = std::move(read.records_);
  }

  template <class M>
  static void save(const M& m, detail::checkpoint_writer& w) {
    const auto& b = m.blocks;
    w.put(static_cast<std::uint64_t>(b.bodies.size()));
    for (const auto& body : b.bodies) w.put(body);
    w.put(b.nodes.x), w.put(b.nodes.x0), w.put(b.nodes.v), w.put(b.nodes.f), w.put(b.nodes.m);
    w.put(b.nodes.fixed), w.put(b.nodes.v_prescribed);
    w.put(b.elements.nodes), w.put(b.elements.stress), w.put(b.elements.state);
    w.put(b.elements.alive), w.put(b.elements.body), w.put(b.elements.volume0);
    w.put(b.gravity), w.put(b.damping), w.put(b.time);
    const auto& p = m.particles;
    w.put(p.x), w.put(p.v), w.put(p.q), w.put(p.w), w.put(p.r), w.put(p.m), w.put(p.inertia);
    w.put(p.f), w.put(p.torque), w.put(p.material), w.put(p.fixed);
    w.put(m.particle_x0), w.put(m.particle_origin);
    w.put(m.settings), w.put(m.generation_params);
    std::ostringstream rng;
    rng << m.rng;  // the standard text form of the engine state
    w.put(rng.str());
    w.put(m.replacements), w.put(m.time), w.put(m.step_count);
    w.put(m.gravity_), w.put(m.dt_), w.put(m.last_step_), w.put(m.auto_step_);
    const auto& table = m.phase_.table();
    w.put(m.topology_changed_), w.put(table.materials()), w.put(table.entries()),
        w.put(table.entries_set());
    w.put(m.body_material_), w.put(m.cell_body_), w.put(m.live_incidence_);
    w.put(m.facets_), w.put(m.facet_local_), w.put(m.semi_springs_.springs);
    save_history(m.phase_.history(), w);
    save_history(m.semi_springs_.history, w);
    w.put(m.pending_stress_);
  }

  template <class M>
  static void load(M& m, detail::checkpoint_reader& r, checkpoint_extras* extras = nullptr) {
    constexpr int D = M::D;
    using E = typename M::element_type;
    using L = typename M::block_law_type;
    using body_type = block_body<L>;
    checkpoint_extras read_extras;
    load_extras(r, &read_extras);
    std::size_t at = r.position();
    std::uint64_t body_count = 0;
    r.get(body_count, "body count");
    r.check(body_count < (std::uint64_t{1} << 31), at, "implausible body count ", body_count);
    std::vector<body_type> bodies;
    for (std::uint64_t i = 0; i < body_count; ++i) {
      body_type body;
      r.get(body, "body");
      bodies.push_back(body);
    }
    node_store<D> nodes;
    at = r.position();
    r.get(nodes.x, "node positions"), r.get(nodes.x0, "node reference positions");
    r.get(nodes.v, "node velocities"), r.get(nodes.f, "node forces");
    r.get(nodes.m, "node masses"), r.get(nodes.fixed, "node fixity");
    r.get(nodes.v_prescribed, "prescribed node velocities");
    const std::size_t nn = nodes.x.size();
    r.check(nodes.x0.size() == nn && nodes.v.size() == nn && nodes.f.size() == nn &&
                nodes.m.size() == nn && nodes.fixed.size() == nn && nodes.v_prescribed.size() == nn,
            at, "node arrays of different lengths");
    for (std::size_t i = 0; i < nodes.x.size(); ++i)
      r.check(nodes.x[i].allFinite() && nodes.v[i].allFinite() && std::isfinite(nodes.m[i]), at,
              "block node ", i, " has a non-finite position, velocity or mass");
    element_store<E, L> elements;
    at = r.position();
    r.get(elements.nodes, "element connectivity"), r.get(elements.stress, "element stresses");
    r.get(elements.state, "element law states"), r.get(elements.alive, "element alive flags");
    r.get(elements.body, "element bodies"), r.get(elements.volume0, "element volumes");
    const std::size_t ne = elements.nodes.size();
    r.check(elements.stress.size() == ne && elements.state.size() == ne &&
                elements.alive.size() == ne && elements.body.size() == ne &&
                elements.volume0.size() == ne,
            at, "element arrays of different lengths");
    for (std::size_t e = 0; e < ne; ++e)
      for (index id : elements.nodes[e])
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, at, "element ", e, " refers to node ",
                id, " of ", nn);
    index node_end = 0, element_end = 0;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const body_type& body = bodies[i];
      r.check(body.first_node == node_end && body.node_count > 0 &&
                  body.node_count <= index(nn) - node_end && body.first_element == element_end &&
                  body.element_count > 0 && body.element_count <= index(ne) - element_end,
              at, "body ", i, " does not continue the node and element ranges");
      node_end += body.node_count;
      element_end += body.element_count;
      for (index e = body.first_element; e < element_end && e < index(ne); ++e)
        r.check(elements.body[e] == index(i), at, "element ", e, " is not in body ", i);
    }
    r.check(static_cast<std::size_t>(node_end) == nn && static_cast<std::size_t>(element_end) == ne,
            at, "bodies cover ", node_end, " nodes and ", element_end,
            " elements, the stores hold ", nn, " and ", ne);
    vec<D> block_gravity;
    typename M::damping_type damping = m.blocks.damping;
    double block_time = 0.0;
    r.get(block_gravity, "block gravity"), r.get(damping, "damping policy");
    r.get(block_time, "block time");

    particle_store<D> p;
    at = r.position();
    r.get(p.x, "particle centres"), r.get(p.v, "particle velocities");
    r.get(p.q, "particle rotations"), r.get(p.w, "particle angular velocities");
    r.get(p.r, "particle radii"), r.get(p.m, "particle masses");
    r.get(p.inertia, "particle inertias"), r.get(p.f, "particle forces");
    r.get(p.torque, "particle torques"), r.get(p.material, "particle materials");
    r.get(p.fixed, "particle fixity");
    const std::size_t np = p.x.size();
    for (std::size_t i = 0; i < p.x.size() && i < p.r.size() && i < p.m.size(); ++i)
      r.check(p.x[i].allFinite() && std::isfinite(p.r[i]) && p.r[i] > 0.0 &&
                  std::isfinite(p.m[i]) && p.m[i] > 0.0,
              at, "particle ", i, " has a non-finite centre or a radius or mass that is not > 0");
    r.check(p.v.size() == np && p.q.size() == np && p.w.size() == np && p.r.size() == np &&
                p.m.size() == np && p.inertia.size() == np && p.f.size() == np &&
                p.torque.size() == np && p.material.size() == np && p.fixed.size() == np,
            at, "particle arrays of different lengths");
    std::vector<vec<D>> particle_x0;
    std::vector<index> particle_origin;
    at = r.position();
    r.get(particle_x0, "particle start positions"), r.get(particle_origin, "particle origins");
    r.check(particle_x0.size() == np && particle_origin.size() == np, at,
            "particle start positions or origins do not match the ", np, " particles");

    model_settings settings;
    typename M::generation_type::params generation;
    std::string rng_text;
    at = r.position();
    r.get(settings, "model settings"), r.get(generation, "generation parameters");
    r.check(flag_byte(settings.lock_rotation) && flag_byte(settings.replacement) &&
                flag_byte(settings.bond_new_contacts) &&
                static_cast<std::uint8_t>(settings.bond_strength) <= 1,
            at, "a model setting flag is not 0 or 1");
    at = r.position();
    r.get(rng_text, "random engine state");
    std::mt19937_64 rng;
    {
      std::istringstream in(rng_text);
      in >> rng;
      r.check(!in.fail(), at, "random engine state does not parse");
    }
    std::vector<replacement_record> replacements;
    double time = 0.0, dt = 0.0, last_step = 0.0;
    long long step_count = 0;
    vec<D> gravity;
    std::uint8_t auto_step = 1, topology_changed = 1;
    int materials = 0;
    r.get(replacements, "replacement records"), r.get(time, "time");
    r.get(step_count, "step count");
    at = r.position();
    r.get(gravity, "gravity"), r.get(dt, "time step"), r.get(last_step, "last step");
    r.check(std::isfinite(dt) && dt >= 0.0 && std::isfinite(last_step) && last_step >= 0.0, at,
            "time step ", dt, " or last step ", last_step, " is not a finite value >= 0");
    at = r.position();
    r.get(auto_step, "automatic step flag"), r.get(topology_changed, "topology flag");
    r.check(auto_step <= 1 && topology_changed <= 1, at, "step or topology flag is not 0 or 1");
    at = r.position();
    r.get(materials, "contact material count");
    std::vector<typename M::params> table;
    std::vector<char> set;
    r.get(table, "contact parameter table"), r.get(set, "contact parameter flags");
    r.check(materials >= 0 && table.size() == std::size_t(materials) * std::size_t(materials) &&
                set.size() == table.size(),
            at, "contact parameter table of ", table.size(), " entries for ", materials,
            " materials");
    std::vector<int> body_material, cell_body, live_incidence, facet_local;
    std::vector<facet<D>> facets;
    std::vector<semi_spring<D>> springs;
    at = r.position();
    r.get(body_material, "body contact materials"), r.get(cell_body, "cell bodies");
    r.get(live_incidence, "live incidence"), r.get(facets, "free facets");
    r.get(facet_local, "facet local numbers"), r.get(springs, "semi-springs");
    r.check(body_material.size() == bodies.size() && facet_local.size() == facets.size(), at,
            "cached topology does not match the bodies");
    r.check(cell_body.empty() || cell_body.size() == ne, at, "cell bodies for ", cell_body.size(),
            " of ", ne, " elements");
    for (int b : cell_body)
      r.check(b >= 0 && static_cast<std::size_t>(b) < bodies.size(), at, "cell of body ", b, " of ",
              bodies.size());
    for (int material : body_material)
      r.check(material >= 0, at, "body contact material ", material);
    for (int local : facet_local)
      r.check(local >= 0 && local <= D, at, "facet local number ", local, " of a cell of ", D + 1,
              " nodes");
    for (const auto& f : facets) {
      r.check(f.cell >= 0 && static_cast<std::size_t>(f.cell) < ne, at, "facet of cell ", f.cell,
              " of ", ne);
      for (index id : f.nodes)
        r.check(id >= 0 && static_cast<std::size_t>(id) < nn, at, "facet node ", id, " of ", nn);
    }
    for (const auto& s : springs)
      r.check(s.facet >= 0 && static_cast<std::size_t>(s.facet) < facets.size(), at,
              "semi-spring on facet ", s.facet, " of ", facets.size());
    contact_history<typename M::state> particle_history, block_history;
    at = r.position();
    load_history<M>(particle_history, r, "particle contact history");
    // The particle phase makes every pair of this history a candidate at its next rebuild.
    for (const contact_key& k : particle_history.keys()) {
      const bool pair = k.kind == contact_kind::particle_particle;
      r.check((pair || k.kind == contact_kind::particle_block) && k.a >= 0 &&
                  static_cast<std::size_t>(k.a) < np && k.b >= 0 &&
                  (pair ? k.a < k.b && static_cast<std::size_t>(k.b) < np
                        : static_cast<std::size_t>(k.b) < ne),
              at, "particle contact (", k.a, ", ", k.b, ") for ", np, " particles and ", ne,
              " elements");
    }
    load_history<M>(block_history, r, "block contact history");
    std::vector<std::pair<index, voigt>> pending;
    r.get(pending, "pending generated-contact stresses");
    r.check(r.done(), r.position(), "payload has trailing bytes");

    // Rebuild the block system through add_body (which also builds the node–element incidence),
    // from the reference positions, then put the saved state over it.
    decltype(m.blocks) blocks(damping);
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const body_type& body = bodies[i];
      simplex_mesh<D> mesh;
      for (index n = 0; n < body.node_count; ++n)
        mesh.nodes.push_back(nodes.x0[body.first_node + n]);
      for (index e = 0; e < body.element_count; ++e) {
        auto cell = elements.nodes[body.first_element + e];
        for (index& id : cell) {
          r.check(id >= body.first_node && id < body.first_node + body.node_count, at, "element ",
                  body.first_element + e, " uses node ", id, " outside its body ", i);
          id -= body.first_node;
        }
        mesh.cells.push_back(cell);
      }
      blocks.add_body(mesh, body.material);
    }
    blocks.nodes = std::move(nodes);
    blocks.elements = std::move(elements);
    blocks.gravity = block_gravity;
    blocks.time = block_time;

    m.blocks = std::move(blocks);
    m.particles = std::move(p);
    m.particle_x0 = std::move(particle_x0);
    m.particle_origin = std::move(particle_origin);
    m.settings = settings;
    m.generation_params = generation;
    m.rng = rng;
    m.replacements = std::move(replacements);
    m.time = time;
    m.step_count = step_count;
    m.gravity_ = gravity;
    m.dt_ = dt;
    m.last_step_ = last_step;
    m.auto_step_ = auto_step != 0;
    m.topology_changed_ = topology_changed != 0;
    m.phase_.table() =
        contact_table<typename M::params>::restore(materials, std::move(table), std::move(set));
    m.body_material_ = std::move(body_material);
    m.cell_body_ = std::move(cell_body);
    m.live_incidence_ = std::move(live_incidence);
    m.facets_ = std::move(facets);
    m.facet_local_ = std::move(facet_local);
    m.semi_springs_.springs = std::move(springs);
    m.semi_springs_.history = std::move(block_history);
    m.pending_stress_ = std::move(pending);
    m.restored(particle_history);
    if (extras) {
      extras->records_ = std::move(read_extras.records_);
      extras->source = r.source();
    }
  }

 private:
  /// Whether the byte of a stored bool is 0 or 1 (looked at as a byte: loading a bool that
  /// holds another value is undefined).
  static bool flag_byte(const bool& b) {
    unsigned char byte = 0;
    std::memcpy(&byte, &b, 1);
    return byte <= 1;
  }
  template <class H>
  static void save_history(const H& h, detail::checkpoint_writer& w) {
    const auto keys = h.keys();
    w.put(std::vector<contact_key>(keys.begin(), keys.end()));
    std::vector<std::remove_cvref_t<decltype(h.state(0))>> states;
    for (index i = 0; i < h.size(); ++i) states.push_back(h.state(i));
    w.put(states);
  }
  template <class M, class H>
  static void load_history(H& h, detail::checkpoint_reader& r, const char* what) {
    std::vector<contact_key> keys;
    std::vector<std::remove_cvref_t<decltype(h.state(0))>> states;
    const std::size_t at = r.position();
    r.get(keys, what), r.get(states, what);
    r.check(keys.size() == states.size(), at, what, ": ", keys.size(), " keys but ", states.size(),
            " states");
    for (const auto& state : states)
      if constexpr (contact_law_traits<typename M::contact_law_type, M::D>::has_started_flag)
        r.check(flag_byte(state.started), at, what, ": a contact state flag is not 0 or 1");
    for (std::size_t i = 1; i < keys.size(); ++i)
      r.check(keys[i - 1] < keys[i], at, what, ": keys not sorted at ", i);
    h.clear();
    h.merge(keys);
    for (std::size_t i = 0; i < keys.size(); ++i) h.state(static_cast<index>(i)) = states[i];
  }
};

/// The checkpoint of `m` as bytes (header, payload, checksum), with the run's `extras` if any.
template <class Config>
std::vector<unsigned char> checkpoint_bytes(const model<Config>& m,
                                            const checkpoint_extras* extras = nullptr) {
  using M = model<Config>;
  detail::checkpoint_writer payload;
  checkpoint_access::save_extras(extras, payload);
  checkpoint_access::save(m, payload);
  detail::checkpoint_writer out;
  out.bytes.insert(out.bytes.end(), std::begin(detail::checkpoint_magic),
                   std::end(detail::checkpoint_magic));
  out.put(checkpoint_version);
  out.put(static_cast<std::uint32_t>(M::D));
  out.put(checkpoint_access::fingerprint<M>());
  out.put(static_cast<std::uint64_t>(payload.bytes.size()));
  out.bytes.insert(out.bytes.end(), payload.bytes.begin(), payload.bytes.end());
  out.put(detail::fnv1a(out.bytes));
  return std::move(out.bytes);
}

namespace detail {

/// The first checks of checkpoint bytes: long enough for a header and a checksum, the magic, the
/// format version (each failure a bpcm::error naming `source` and the byte).
inline void check_header(std::span<const unsigned char> bytes, const std::string& source) {
  require(bytes.size() >= checkpoint_header_size + 8, source, ": byte ", bytes.size(),
          ": truncated: ", bytes.size(), " bytes, a checkpoint has at least ",
          checkpoint_header_size + 8);
  require(std::memcmp(bytes.data(), checkpoint_magic, 8) == 0, source,
          ": byte 0: not a bpcm checkpoint (no BPCMCKPT magic)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, sizeof version);
  require(version == checkpoint_version, source, ": byte 8: checkpoint format version ", version,
          ", this build reads version ", checkpoint_version);
}

/// The payload of checkpoint bytes after the checks that need no model: the header's, then the
/// payload size and the checksum.
inline std::span<const unsigned char> checked_payload(std::span<const unsigned char> bytes,
                                                      const std::string& source) {
  check_header(bytes, source);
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
  checkpoint_access::load_extras(reader, &extras);
  extras.source = path.string();
  return extras;
}

/// Writes the checkpoint atomically: into `<path>.tmp`, flushed to disk, then renamed over
/// `path`, so that `path` is always either the previous or the new complete checkpoint.
template <class Config>
void write_checkpoint(const model<Config>& m, const std::filesystem::path& path,
                      const checkpoint_extras* extras = nullptr) {
  const std::vector<unsigned char> bytes = checkpoint_bytes(m, extras);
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

/// Reads a checkpoint file into `m` (see restore_checkpoint), its extras into `extras` if given.
template <class Config>
void read_checkpoint(model<Config>& m, const std::filesystem::path& path,
                     checkpoint_extras* extras = nullptr) {
  restore_checkpoint(m, detail::read_file_bytes(path), path.string(), extras);
}

}  // namespace bpcm
