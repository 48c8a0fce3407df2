#pragma once
/// \file
/// The particle decomposition that mpi::distributed_dem and mpi::distributed_model share: a
/// system whose particles are divided among the ranks of a communicator, each rank holding its
/// own particles and their ghosts in one store, in the order of their global ids, and running
/// the one-rank engine on it (docs/mpi.md "The results are those of one rank, bit for bit").
///
/// `decomposed<Host>` keeps the regions (recursive coordinate bisection, mpi/rcb.hpp), the
/// global ids and owners of the store, the ghost lists, the redistribution at the rebuilds and
/// the ghost update after every step. `Host` says how to reach into the system it decomposes
/// (its particles, contact history, periodic box, skin and step) and what else travels with a
/// particle (`Host::extra`: where a particle started, the element it came from, …). A host is
/// a traits struct of static functions:
///
///     using system = …;                     // the one-rank system type
///     static constexpr int dim;             // its dimension
///     using state = …; using law = …;       // contact state and law
///     using extra = …;                      // trivially copyable, travels with each particle
///     static const periodic_box<dim>& box(const system&);
///     static double reach_margin(const system&, double r_max);  // beyond 2 r_max: tolerance
///                                                               // + skin of the candidates
///     static bool needs_rebuild(const system&);   // the skin's trigger
///     static extra extra_of(const system&, index i);
///     static void install(system&, particle_store<dim>, std::vector<extra>,
///                         std::vector<index> ids, std::vector<std::uint8_t> ghost,
///                         contact_history<state>);  // ids and ghost empty: the whole scene
///     static void check(const system&);           // a scene it cannot decompose: an error
///     static double time_step(const system&);
///
/// The system also has public `particles`, `history()`, `contacts()` and `time`.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bpcm/core/error.hpp"
#include "bpcm/couple/particle_block_force.hpp"
#include "bpcm/detect/periodic.hpp"
#include "bpcm/io/checkpoint.hpp"
#include "bpcm/law/contact_history.hpp"
#include "bpcm/law/traits.hpp"
#include "bpcm/mpi/communicator.hpp"
#include "bpcm/mpi/rcb.hpp"
#include "bpcm/particle/particle_store.hpp"

namespace bpcm::mpi {

/// A host whose particles carry nothing beyond the store.
struct no_extra {};

template <class Host>
class decomposed {
 public:
  using system = typename Host::system;
  static constexpr int D = Host::dim;
  using state = typename Host::state;
  using law = typename Host::law;
  using extra = typename Host::extra;
  static_assert(std::is_trivially_destructible_v<extra>, "a particle's extra travels as its bytes");

  struct settings {
    /// Decompose again when the heaviest rank's weight exceeds this × the mean (checked at
    /// every rebuild); the regions of the first rebuild are always computed.
    double rebalance_threshold = 1.1;
  };

  /// Decomposes `whole`, the complete scene, which every rank builds identically. A scene that
  /// has run keeps its contact states and its clock.
  decomposed(communicator comm, system whole, settings s, const char* name)
      : comm_(comm), settings_(s), name_(name), local_(std::move(whole)) {
    check_settings();
    const index n = local_.particles.size();
    global_count_ = comm_.sum(static_cast<long long>(n)) / comm_.size();
    require(comm_.sum(static_cast<long long>(n)) == global_count_ * comm_.size(), name_,
            ": the ranks built scenes of different sizes (", n, " particles here)");
    ids_.resize(static_cast<std::size_t>(n));
    std::iota(ids_.begin(), ids_.end(), index{0});
    owner_.assign(static_cast<std::size_t>(n), comm_.rank());
    redistribute(/*whole scene on every rank*/ true);
  }

  /// Decomposes a scene built in parts: `part` holds this rank's share of the particles, whose
  /// global ids are `ids` (ascending; all parts together hold every id of 0 … N − 1 once), and
  /// everything else of the whole scene, the same on every rank.
  decomposed(communicator comm, system part, std::vector<index> ids, settings s, const char* name)
      : comm_(comm), settings_(s), name_(name), local_(std::move(part)) {
    check_settings();
    const index n = local_.particles.size();
    // Every check is agreed by all ranks before one of them stops, so that none is left waiting.
    std::string problem;
    if (static_cast<index>(ids.size()) != n)
      problem = detail::concat(name_, ": ", ids.size(), " global ids for the ", n,
                               " particles of rank ", comm_.rank(), "'s part");
    for (std::size_t i = 1; i < ids.size() && problem.empty(); ++i)
      if (ids[i] <= ids[i - 1])
        problem = detail::concat(name_, ": the global ids of rank ", comm_.rank(),
                                 "'s part must ascend, got ", ids[i], " after ", ids[i - 1]);
    require(
        !comm_.any(!problem.empty()),
        problem.empty() ? detail::concat(name_, ": another rank's part is malformed") : problem);
    global_count_ = comm_.sum(static_cast<long long>(n));
    const bool out_of_range =
        !ids.empty() && (ids.front() < 0 || static_cast<long long>(ids.back()) >= global_count_);
    require(!comm_.any(out_of_range), name_, ": global ids must lie in [0, ", global_count_,
            "), the particles of all parts");
    const double dt = Host::time_step(local_);
    require(comm_.min(dt) == comm_.max(dt), name_, ": the parts have different time steps (", dt,
            " s on rank ", comm_.rank(), ")");
    ids_ = std::move(ids);
    owner_.assign(static_cast<std::size_t>(n), comm_.rank());
    redistribute(false);
    // Each id arrives at its owner once per part that holds it.
    bool twice = false;
    for (std::size_t i = 1; i < ids_.size(); ++i) twice = twice || ids_[i] == ids_[i - 1];
    require(!comm_.any(twice), name_, ": a global id is in more than one part");
  }

  // ---- what a rank holds ----

  /// This rank's system: its particles and ghosts, in the order of their global ids.
  system& local() { return local_; }
  const system& local() const { return local_; }
  /// Global id of every particle of local().
  const std::vector<index>& ids() const { return ids_; }
  bool owns(index i) const { return owner_[static_cast<std::size_t>(i)] == comm_.rank(); }
  index owned_count() const {
    return static_cast<index>(std::count(owner_.begin(), owner_.end(), comm_.rank()));
  }
  index ghost_count() const { return local_.particles.size() - owned_count(); }
  long long global_count() const { return global_count_; }
  /// Decompositions computed so far (the first one included).
  long long decompositions() const { return decompositions_; }
  /// Redistributions so far, the first one included: the Verlet rebuilds of the run.
  long long redistributions() const { return redistributions_; }
  /// Heaviest rank's weight / mean weight at the last redistribution.
  double imbalance() const { return imbalance_; }
  const rcb_partition<D>& partition() const { return rcb_; }
  communicator& comm() { return comm_; }
  double time() const { return local_.time; }

  // ---- reductions in the one-rank order ----

  /// The whole particle store, in the order of the global ids, on `root` (empty elsewhere).
  particle_store<D> gather(int root = 0) {
    std::vector<byte_buffer> all = comm_.gather(owned_particles(), root);
    std::vector<record> records;
    std::vector<contact_key> keys;
    std::vector<state> states;
    if (comm_.rank() == root) whole_scene(all, records, keys, states);
    particle_store<D> ps;
    for (const record& r : records) add_record(ps, r);
    return ps;
  }

  /// Number of contacts of the last step (pairs counted on the owner of their lower-id particle,
  /// particle–block contacts on the particle's owner).
  long long contact_count() const {
    long long n = 0;
    for (const auto& c : local_.contacts()) n += owns(c.key.a) ? 1 : 0;
    return comm_.sum(n);
  }

  /// The whole scene as one system on every rank, in the order of the global ids, with its
  /// contact states and clock: it continues on one rank, or is decomposed again on any number
  /// of ranks, with the results of the uninterrupted run (a restart across rank counts;
  /// docs/mpi.md for periodic scenes).
  system gather_system() { return *gather_system_on(0, true); }

  /// Adds to `nodes` the particle–block reactions of every rank, in the one-rank order: `mine`
  /// are this rank's records (particle_phase::block_reactions, local particle numbers), of
  /// which those of its own particles are sent to all ranks; each rank sorts all of them by
  /// global key (particle, cell) and adds them with the operations one rank performs.
  void add_block_reactions(node_store<D>& nodes, const std::vector<block_reaction<D>>& mine) {
    gather_owned(mine, reactions_, [](const auto& x, const auto& y) { return x.key < y.key; });
    for (const block_reaction<D>& r : reactions_) r.add_to(nodes);
  }

  /// Every rank's records of the contacts of its own particles, on every rank, in the one-rank
  /// order `before`: `mine` holds this rank's records of particle–block contacts (local particle
  /// numbers in key.a), `all` receives them all with global ids. The buffers keep their capacity
  /// (an exchange of every step).
  template <class Record, class Before>
  void gather_owned(const std::vector<Record>& mine, std::vector<Record>& all, Before before) {
    records_out_.clear();
    for (Record r : mine) {
      if (!owns(r.key.a)) continue;
      r.key.a = ids_[static_cast<std::size_t>(r.key.a)];
      records_out_.put(r);
    }
    comm_.all_gather(records_out_, records_in_);
    all.clear();
    while (!records_in_.done()) all.push_back(records_in_.template get<Record>());
    std::sort(all.begin(), all.end(), before);
  }

 protected:
  /// Every rank throws `problem` of rank `from` if it is not empty there.
  void agree_on(const std::string& problem, int from) {
    byte_buffer b;
    if (comm_.rank() == from)
      for (char c : problem) b.put(c);
    comm_.broadcast(b, from);
    if (b.size() == 0) return;
    std::string text;
    while (!b.done()) text += b.get<char>();
    rethrow(text);
  }

  /// Runs `write` (a file's writing) on rank 0; an error there stops every rank with it.
  template <class Write>
  void on_root(Write&& write) {
    std::string problem;
    if (comm_.rank() == 0) try {
        write();
      } catch (const std::exception& e) {
        problem = e.what();
      }
    agree_on(problem, 0);
  }

  /// The bytes of the file at `path`, read by rank 0, on every rank (a machine of many nodes
  /// need not share a file system); a file that rank 0 cannot read stops every rank with its
  /// error.
  static std::vector<unsigned char> file_from_root(communicator comm,
                                                   const std::filesystem::path& path) {
    byte_buffer message;  // one byte 1 and the file, or one byte 0 and the error
    if (comm.rank() == 0) {
      try {
        const std::vector<unsigned char> file = detail::read_file_bytes(path);
        message.put(static_cast<unsigned char>(1));
        for (unsigned char c : file) message.put(c);
      } catch (const std::exception& e) {
        message.clear();
        message.put(static_cast<unsigned char>(0));
        for (const char* c = e.what(); *c; ++c) message.put(*c);
      }
    }
    comm.broadcast(message, 0);
    const auto ok = message.get<unsigned char>();
    const auto* rest = reinterpret_cast<const unsigned char*>(message.bytes().data()) + 1;
    const std::size_t n = message.size() - 1;
    if (!ok) rethrow(std::string(reinterpret_cast<const char*>(rest), n));
    return std::vector<unsigned char>(rest, rest + n);
  }

  /// Throws the bpcm::error whose message is `what` (which has its "bpcm: " already).
  [[noreturn]] static void rethrow(const std::string& what) {
    const std::string prefix = "bpcm: ";
    fail(what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size()) : what);
  }

  /// The rebuild test of every step (one reduction; just distributed: the local system
  /// rebuilds at this step anyway), and the redistribution if any rank's skin asks for it.
  void redistribute_if_due() {
    if (!fresh_ && (added_ || comm_.any(Host::needs_rebuild(local_)))) redistribute(false);
    fresh_ = false;
    added_ = false;
  }

  /// Particles appended to the local store from `first` on, the same on every rank (the
  /// particles of a replacement). They get the global ids after the last and the owners of
  /// their regions, and join the ghost updates of the ranks within the ghost reach, which every
  /// rank works out alike, so the decomposition holds them without a redistribution: one at a
  /// step that one rank does not rebuild at would end the candidates' states early. A rank keeps
  /// the others too, as copies beyond its reach, until its next redistribution; like a ghost,
  /// such a copy cannot meet an owned particle before the skin asks for a rebuild. Returns this
  /// rank's ghost flag for each new particle.
  std::vector<std::uint8_t> adopt(index first) {
    const particle_store<D>& ps = local_.particles;
    std::vector<std::uint8_t> ghost;
    double r_new = 0.0;
    for (index i = first; i < ps.size(); ++i) r_new = std::max(r_new, ps.r[i]);
    // A particle larger than the reach allows: the next step redistributes (and cuts the states
    // of the candidates out of contact short).
    if (r_new > reach_radius_) added_ = true;
    std::vector<int> ghosts_of;
    for (index i = first; i < ps.size(); ++i) {
      const vec<D> x = wrapped(ps.x[i]);
      const int owner = rcb_.owner(x);
      ids_.push_back(static_cast<index>(global_count_ + (i - first)));
      owner_.push_back(owner);
      ghosts_of.clear();
      ranks_near(x, reach_, [&](int r) {
        if (r != owner && std::find(ghosts_of.begin(), ghosts_of.end(), r) == ghosts_of.end())
          ghosts_of.push_back(r);
      });
      const bool here =
          std::find(ghosts_of.begin(), ghosts_of.end(), comm_.rank()) != ghosts_of.end();
      if (owner == comm_.rank())
        for (int g : ghosts_of) send_to_[static_cast<std::size_t>(g)].push_back(i);
      else if (here)
        recv_from_[static_cast<std::size_t>(owner)].push_back(i);
      ghost.push_back(owner != comm_.rank() ? 1 : 0);
    }
    global_count_ += ps.size() - first;
    neighbours_.clear();
    for (int r = 0; r < comm_.size(); ++r)
      if (!send_to_[static_cast<std::size_t>(r)].empty() ||
          !recv_from_[static_cast<std::size_t>(r)].empty())
        neighbours_.push_back(r);
    return ghost;
  }

  /// The whole scene on `root`, and on every rank when `everywhere` (nothing elsewhere
  /// otherwise).
  std::optional<system> gather_system_on(int root, bool everywhere) {
    std::optional<system> out;
    if (everywhere || comm_.rank() == root) out.emplace();
    gather_system_into(root, everywhere, out ? &*out : nullptr);
    return out;
  }

  /// gather_system_on into `out` (on `root`, and on every rank when `everywhere`; null
  /// elsewhere), which keeps its storage: a gather of every sample of a run allocates little.
  void gather_system_into(int root, bool everywhere, system* out) {
    byte_buffer mine = owned_particles();
    put_owned_states(mine);
    std::vector<byte_buffer> all = comm_.gather(mine, root);
    std::vector<record> records;
    std::vector<contact_key> keys;
    std::vector<state> states;
    if (comm_.rank() == root) whole_scene(all, records, keys, states);
    if (everywhere) {
      // One rank's message: the records, then the keys and states, in global order.
      byte_buffer whole;
      if (comm_.rank() == root) {
        whole.put(static_cast<long long>(records.size()));
        whole.put_all(std::span<const record>(records));
        whole.put(static_cast<long long>(keys.size()));
        whole.put_all(std::span<const contact_key>(keys));
        whole.put_all(std::span<const state>(states));
      }
      comm_.broadcast(whole, root);
      if (comm_.rank() != root) {
        records = whole.get_all<record>(static_cast<std::size_t>(whole.get<long long>()));
        const auto m = static_cast<std::size_t>(whole.get<long long>());
        keys = whole.get_all<contact_key>(m);
        states = whole.get_all<state>(m);
      }
    }
    if (!out) return;
    *out = local_;
    particle_store<D> store;
    std::vector<extra> extras;
    extras.reserve(records.size());
    for (const record& r : records) {
      add_record(store, r);
      extras.push_back(r.more);
    }
    Host::install(*out, std::move(store), std::move(extras), {}, {},
                  contact_history<state>::of(keys, states));
  }

  communicator comm_;

 private:
  void check_settings() const {
    require(settings_.rebalance_threshold >= 1.0, name_, " rebalance_threshold must be >= 1, got ",
            settings_.rebalance_threshold);
    Host::check(local_);
  }

  /// One particle as it travels.
  struct record {
    index id;
    vec<D> x, v;
    rotation<D> q;
    angular<D> w;
    vec<D> f;  ///< the force and torque of the last step (what an energy budget reads)
    angular<D> torque;
    double r, m, inertia;
    int material;
    std::uint8_t fixed;
    extra more;
  };

  record record_of(const particle_store<D>& ps, index i) const {
    return record{ids_[static_cast<std::size_t>(i)],
                  ps.x[i],
                  ps.v[i],
                  ps.q[i],
                  ps.w[i],
                  ps.f[i],
                  ps.torque[i],
                  ps.r[i],
                  ps.m[i],
                  ps.inertia[i],
                  ps.material[i],
                  ps.fixed[i],
                  Host::extra_of(local_, i)};
  }

  static void add_record(particle_store<D>& ps, const record& r) {
    ps.x.push_back(r.x);
    ps.v.push_back(r.v);
    ps.q.push_back(r.q);
    ps.w.push_back(r.w);
    ps.r.push_back(r.r);
    ps.m.push_back(r.m);
    ps.inertia.push_back(r.inertia);
    ps.f.push_back(r.f);
    ps.torque.push_back(r.torque);
    ps.material.push_back(r.material);
    ps.fixed.push_back(r.fixed);
  }

  /// The whole scene from every rank's gathered message (particle records, then (key, state)
  /// entries with global ids): the records at their global ids, the keys sorted with their
  /// states.
  void whole_scene(std::vector<byte_buffer>& all, std::vector<record>& records,
                   std::vector<contact_key>& keys, std::vector<state>& states) const {
    records.assign(static_cast<std::size_t>(global_count_), record{});
    std::vector<char> placed(records.size(), 0);
    std::vector<contact_key> unsorted_keys;
    std::vector<state> unsorted_states;
    for (byte_buffer& b : all)
      while (!b.done()) {
        if (b.get<int>() == particle_tag) {
          const record r = b.get<record>();
          const auto at = static_cast<std::size_t>(r.id);
          require(r.id >= 0 && at < records.size() && !placed[at], name_, ": particle id ", r.id,
                  " out of range or owned twice in a gather of ", records.size());
          records[at] = r;
          placed[at] = 1;
        } else {
          unsorted_keys.push_back(b.get<contact_key>());
          unsorted_states.push_back(b.get<state>());
        }
      }
    require(std::find(placed.begin(), placed.end(), 0) == placed.end(), name_, ": a gather of ",
            records.size(), " particles missed one");
    std::vector<std::size_t> order(unsorted_keys.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t x, std::size_t y) { return unsorted_keys[x] < unsorted_keys[y]; });
    keys.clear();
    states.clear();
    keys.reserve(order.size());
    states.reserve(order.size());
    for (std::size_t i : order) {
      keys.push_back(unsorted_keys[i]);
      states.push_back(unsorted_states[i]);
    }
  }

  static constexpr int particle_tag = 1, state_tag = 2;

  /// The particles this rank owns, as tagged records.
  byte_buffer owned_particles() const {
    byte_buffer b;
    const particle_store<D>& ps = local_.particles;
    for (index i = 0; i < ps.size(); ++i)
      if (owns(i)) b.put(particle_tag), b.put(record_of(ps, i));
    return b;
  }

  /// The states of the pairs whose lower particle this rank owns, and of the particle–block
  /// contacts of its particles, as tagged entries with global ids.
  void put_owned_states(byte_buffer& b) const {
    const contact_history<state>& h = local_.history();
    for (index j = 0; j < h.size(); ++j) {
      contact_key k = h.keys()[static_cast<std::size_t>(j)];
      if (!owns(k.a)) continue;
      k.a = ids_[static_cast<std::size_t>(k.a)];
      if (k.kind == contact_kind::particle_particle) k.b = ids_[static_cast<std::size_t>(k.b)];
      b.put(state_tag);
      b.put(k);
      b.put(h.state(j));
    }
  }

  std::string bond_error(index a, index b, double reach) const {
    return detail::concat(name_, ": the bond of particles ", a, " and ", b,
                          " reaches beyond the ghost layer (", reach, " m) of rank ", comm_.rank(),
                          ": it would hold one particle and not the other");
  }

  /// Where a particle's position counts for ownership: inside the periodic cell.
  vec<D> wrapped(const vec<D>& x) const {
    vec<D> y = x;
    Host::box(local_).wrap(y);
    return y;
  }

  /// The ghost reach: an owned particle within skin/2 of the region meets, before the next
  /// rebuild, only particles within 2 r_max + tolerance + skin of it (detect/verlet.hpp).
  double ghost_reach() const {
    double r_max = 0.0;
    for (double r : local_.particles.r) r_max = std::max(r_max, r);
    r_max = comm_.max(r_max);
    return 2.0 * r_max + Host::reach_margin(local_, r_max);
  }

  /// Calls fn(rank) for every rank whose region is within `reach` of x, periodic images
  /// included (a rank may be named more than once).
  template <class Fn>
  void ranks_near(const vec<D>& x, double reach, Fn&& fn) const {
    const periodic_box<D>& box = Host::box(local_);
    std::array<std::array<double, 3>, D> shifts{};
    std::array<int, D> count{};
    for (int k = 0; k < D; ++k) {
      count[k] = 1;
      shifts[k][0] = 0.0;
      if (!box.periodic[k]) continue;
      if (x[k] - box.lo[k] < reach) shifts[k][count[k]++] = box.length(k);
      if (box.hi[k] - x[k] < reach) shifts[k][count[k]++] = -box.length(k);
    }
    std::array<int, D> c{};
    for (;;) {
      vec<D> y = x;
      for (int k = 0; k < D; ++k) y[k] += shifts[k][c[k]];
      rcb_.near(y, reach, fn);
      int k = 0;
      while (k < D && ++c[k] == count[k]) c[k++] = 0;
      if (k == D) break;
    }
  }

  /// The decomposition when the load is out of balance (always the first time).
  void balance(const std::vector<long long>& weight, const std::vector<vec<D>>& where) {
    long long mine = 0;
    for (long long w : weight) mine += w;
    const long long total = comm_.sum(mine);
    const double heaviest = comm_.max(static_cast<double>(mine));
    imbalance_ = total > 0 ? heaviest * comm_.size() / static_cast<double>(total) : 1.0;
    if (decompositions_ > 0 && imbalance_ <= settings_.rebalance_threshold) return;
    std::vector<double> lo(D, std::numeric_limits<double>::infinity()),
        hi(D, -std::numeric_limits<double>::infinity());
    for (const vec<D>& x : where)
      for (int k = 0; k < D; ++k) lo[k] = std::min(lo[k], x[k]), hi[k] = std::max(hi[k], x[k]);
    comm_.min(lo);
    comm_.max(hi);
    const periodic_box<D>& box = Host::box(local_);
    vec<D> l, h;
    for (int k = 0; k < D; ++k) {
      l[k] = box.periodic[k] ? box.lo[k] : lo[k];
      h[k] = box.periodic[k] ? box.hi[k] : hi[k];
      if (!(h[k] >= l[k])) l[k] = h[k] = 0.0;  // no particles at all
    }
    rcb_ = rcb_partition<D>::build(comm_, where, weight, l, h);
    ++decompositions_;
  }

 protected:
  /// Sends every particle this rank is the authority for to its owner and its ghost ranks,
  /// with its states and its extra, and builds the rank's store from what arrives.
  void redistribute(bool whole_scene) {
    ++redistributions_;
    std::string bond_problem;  // the first bond this rank finds stretched beyond the reach
    const particle_store<D>& ps = local_.particles;
    const auto n = static_cast<std::size_t>(ps.size());
    // The particles this rank sends: its owned ones (on the first call, the whole scene is on
    // every rank and each takes its share of it by global id, so that every particle is sent
    // once).
    std::vector<index> mine;
    for (std::size_t i = 0; i < n; ++i)
      if (whole_scene
              ? static_cast<long long>(i) * comm_.size() / std::max<long long>(1, global_count_) ==
                    comm_.rank()
              : owner_[i] == comm_.rank())
        mine.push_back(static_cast<index>(i));
    // Weights: 1 + the contacts of each particle (the work of its pairs).
    std::vector<long long> contacts(n, 0);
    const contact_history<state>& h = local_.history();
    for (const contact_key& k : h.keys()) {
      ++contacts[static_cast<std::size_t>(k.a)];
      if (k.kind == contact_kind::particle_particle) ++contacts[static_cast<std::size_t>(k.b)];
    }
    std::vector<long long> weight;
    std::vector<vec<D>> where;
    for (index i : mine) {
      weight.push_back(1 + contacts[static_cast<std::size_t>(i)]);
      where.push_back(wrapped(ps.x[i]));
    }
    balance(weight, where);
    const double reach = ghost_reach();
    reach_ = reach;
    reach_radius_ = 0.0;
    for (double r : ps.r) reach_radius_ = std::max(reach_radius_, r);
    reach_radius_ = comm_.max(reach_radius_);
    // The states of the pairs whose lower particle is sent from here, by particle, in key order.
    std::vector<std::size_t> first(n + 1, 0);
    for (const contact_key& k : h.keys()) ++first[static_cast<std::size_t>(k.a) + 1];
    for (std::size_t i = 0; i < n; ++i) first[i + 1] += first[i];
    std::vector<byte_buffer> out(static_cast<std::size_t>(comm_.size())), in;
    std::vector<int> ghosts_of;
    for (std::size_t j = 0; j < mine.size(); ++j) {
      const index i = mine[j];
      const int owner = rcb_.owner(where[j]);
      ghosts_of.clear();
      ranks_near(where[j], reach, [&](int r) {
        if (r != owner && std::find(ghosts_of.begin(), ghosts_of.end(), r) == ghosts_of.end())
          ghosts_of.push_back(r);
      });
      std::sort(ghosts_of.begin(), ghosts_of.end());
      // An intact bond of i goes with i's packets: its partner's new owner must get one.
      if constexpr (contact_law_traits<law, D>::bondable)
        for (std::size_t s = first[static_cast<std::size_t>(i)];
             s < first[static_cast<std::size_t>(i) + 1] && bond_problem.empty(); ++s) {
          const contact_key& k = h.keys()[s];
          if (k.kind != contact_kind::particle_particle ||
              !law::template intact<D>(h.state(static_cast<index>(s))))
            continue;
          const int partner = rcb_.owner(wrapped(ps.x[k.b]));
          if (partner != owner && !std::binary_search(ghosts_of.begin(), ghosts_of.end(), partner))
            bond_problem = bond_error(ids_[static_cast<std::size_t>(k.a)],
                                      ids_[static_cast<std::size_t>(k.b)], reach);
        }
      const record rec = record_of(ps, i);
      const auto send = [&](int to, bool owned) {
        byte_buffer& b = out[static_cast<std::size_t>(to)];
        b.put(owned ? 1 : 0);
        b.put(owner);
        b.put(rec);
        // The owner learns where its particle's ghosts are.
        b.put(static_cast<int>(owned ? ghosts_of.size() : 0));
        if (owned)
          for (int g : ghosts_of) b.put(g);
        const std::size_t s0 = first[static_cast<std::size_t>(i)],
                          s1 = first[static_cast<std::size_t>(i) + 1];
        b.put(static_cast<long long>(s1 - s0));
        for (std::size_t s = s0; s < s1; ++s) {
          contact_key k = h.keys()[s];
          k.a = ids_[static_cast<std::size_t>(k.a)];
          if (k.kind == contact_kind::particle_particle) k.b = ids_[static_cast<std::size_t>(k.b)];
          b.put(k);
          b.put(h.state(static_cast<index>(s)));
        }
      };
      send(owner, true);
      for (int g : ghosts_of) send(g, false);
    }
    comm_.exchange(out, in);
    // What arrived: particles, each with its owner, ghost ranks and states.
    struct arrival {
      record rec;
      int owner;
      std::vector<int> ghost_ranks;
    };
    std::vector<arrival> got;
    std::vector<std::pair<contact_key, state>> states;
    for (byte_buffer& b : in)
      while (!b.done()) {
        arrival a;
        const bool owned = b.get<int>() != 0;
        a.owner = b.get<int>();
        a.rec = b.get<record>();
        const int g = b.get<int>();
        for (int k = 0; k < g; ++k) a.ghost_ranks.push_back(b.get<int>());
        const auto ns = b.get<long long>();
        for (long long s = 0; s < ns; ++s) {
          const contact_key k = b.get<contact_key>();
          states.push_back({k, b.get<state>()});
        }
        require(owned == (a.owner == comm_.rank()), name_, ": particle ", a.rec.id,
                " arrived with a wrong owner");
        got.push_back(std::move(a));
      }
    std::sort(got.begin(), got.end(),
              [](const arrival& x, const arrival& y) { return x.rec.id < y.rec.id; });
    particle_store<D> store;
    std::vector<extra> extras;
    ids_.clear();
    owner_.clear();
    send_to_.assign(static_cast<std::size_t>(comm_.size()), {});
    recv_from_.assign(static_cast<std::size_t>(comm_.size()), {});
    for (const arrival& a : got) {
      const auto i = static_cast<index>(ids_.size());
      add_record(store, a.rec);
      extras.push_back(a.rec.more);
      ids_.push_back(a.rec.id);
      owner_.push_back(a.owner);
      if (a.owner == comm_.rank())
        for (int g : a.ghost_ranks) send_to_[static_cast<std::size_t>(g)].push_back(i);
      else
        recv_from_[static_cast<std::size_t>(a.owner)].push_back(i);
    }
    neighbours_.clear();
    for (int r = 0; r < comm_.size(); ++r)
      if (!send_to_[static_cast<std::size_t>(r)].empty() ||
          !recv_from_[static_cast<std::size_t>(r)].empty())
        neighbours_.push_back(r);
    // States: kept where both particles are here; a bond that lost its partner is an error.
    const auto local_of = [this](index id) {
      const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
      return it != ids_.end() && *it == id ? static_cast<index>(it - ids_.begin()) : no_index;
    };
    std::vector<std::pair<contact_key, state>> kept;
    for (auto& [k, st] : states) {
      contact_key key = k;
      key.a = local_of(k.a);
      if (k.kind == contact_kind::particle_particle) {
        key.b = local_of(k.b);
        // A pair of two ghosts is not computed here (particle_phase::ghost).
        if (key.b != no_index && owner_[static_cast<std::size_t>(key.a)] != comm_.rank() &&
            owner_[static_cast<std::size_t>(key.b)] != comm_.rank())
          continue;
        if (key.b == no_index) {
          bool bond = false;
          if constexpr (contact_law_traits<law, D>::bondable) bond = law::template intact<D>(st);
          if (bond && owner_[static_cast<std::size_t>(key.a)] == comm_.rank() &&
              bond_problem.empty())
            bond_problem = bond_error(k.a, k.b, reach);
          continue;
        }
      }
      kept.push_back({key, st});
    }
    // Agreed by all ranks, so that none is left waiting in the next reduction.
    require(!comm_.any(!bond_problem.empty()),
            bond_problem.empty()
                ? detail::concat(name_, ": a bond reaches beyond the ghost layer of another rank")
                : bond_problem);
    std::sort(kept.begin(), kept.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<contact_key> keys;
    std::vector<state> sts;
    for (const auto& [k, st] : kept) keys.push_back(k), sts.push_back(st);
    std::vector<std::uint8_t> ghost(owner_.size());
    for (std::size_t i = 0; i < owner_.size(); ++i) ghost[i] = owner_[i] != comm_.rank();
    Host::install(local_, std::move(store), std::move(extras), ids_, std::move(ghost),
                  contact_history<state>::of(keys, sts));
    fresh_ = true;
  }

  /// Owners send the positions and velocities of their particles to the ranks holding ghosts.
  void update_ghosts() {
    if (neighbours_.empty()) return;
    particle_store<D>& ps = local_.particles;
    // The buffers keep their capacity from step to step: no allocation in the step loop.
    std::vector<byte_buffer>& out = ghost_out_;
    std::vector<byte_buffer>& in = ghost_in_;
    out.resize(neighbours_.size());
    in.resize(neighbours_.size());
    constexpr std::size_t bytes = sizeof(vec<D>) * 2 + sizeof(rotation<D>) + sizeof(angular<D>);
    for (std::size_t k = 0; k < neighbours_.size(); ++k) {
      const auto r = static_cast<std::size_t>(neighbours_[k]);
      out[k].clear();
      in[k].clear();
      for (index i : send_to_[r]) {
        out[k].put(ps.x[i]);
        out[k].put(ps.v[i]);
        out[k].put(ps.q[i]);
        out[k].put(ps.w[i]);
      }
      in[k].bytes().resize(bytes * recv_from_[r].size());
    }
    comm_.exchange_known(neighbours_, out, in);
    for (std::size_t k = 0; k < neighbours_.size(); ++k)
      for (index i : recv_from_[static_cast<std::size_t>(neighbours_[k])]) {
        ps.x[i] = in[k].template get<vec<D>>();
        ps.v[i] = in[k].template get<vec<D>>();
        ps.q[i] = in[k].template get<rotation<D>>();
        ps.w[i] = in[k].template get<angular<D>>();
      }
  }

 private:
  settings settings_;
  const char* name_;

 protected:
  system local_;

 private:
  std::vector<index> ids_;  // global id of every local particle, ascending
  std::vector<int> owner_;  // owner rank of every local particle
  std::vector<std::vector<index>> send_to_, recv_from_;  // per rank: local particles, by id
  std::vector<int> neighbours_;
  std::vector<byte_buffer> ghost_out_, ghost_in_;  // the ghost update's, by neighbour
  std::vector<block_reaction<D>> reactions_;       // all ranks', in key order
  byte_buffer records_out_, records_in_;           // gather_owned's
  rcb_partition<D> rcb_;
  long long global_count_ = 0;
  long long decompositions_ = 0, redistributions_ = 0;
  double imbalance_ = 1.0;
  bool fresh_ = false;  // redistributed since the last step
  bool added_ = false;  // particles too large for the reach appended since the last step (adopt)
  double reach_ = 0.0;  // the ghost reach of the last redistribution
  double reach_radius_ = 0.0;  // and the largest radius it was measured for
};

}  // namespace bpcm::mpi
