#pragma once
/// \file
/// The few MPI operations the decomposed engine uses, over a communicator it does not own:
/// reductions whose result does not depend on the order of the ranks (logical or, min, max,
/// integer sums), the exchange of byte buffers between all ranks or between neighbours, and the
/// gather of byte buffers to one rank. Sums of doubles are never reduced by MPI here: their
/// rounding would depend on the rank count, so the engine gathers per-entity values and sums
/// them in the order of their global ids (mpi/distributed_dem.hpp).
///
/// `environment` starts and ends MPI for a program (MPI_THREAD_FUNNELED: only the main thread
/// calls MPI; the OpenMP loops of a rank never do).

// The C API only: the deprecated C++ bindings of OpenMPI and MPICH are neither used nor
// compiled (they do not build warning-free).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "bpcm/core/error.hpp"

namespace bpcm::mpi {

/// MPI_Init_thread … MPI_Finalize for the lifetime of the object (one per program).
class environment {
 public:
  environment(int& argc, char**& argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    require(provided >= MPI_THREAD_FUNNELED,
            "the MPI library does not provide MPI_THREAD_FUNNELED (level ", provided, ")");
  }
  environment(const environment&) = delete;
  environment& operator=(const environment&) = delete;
  ~environment() { MPI_Finalize(); }
};

/// Bytes of trivially copyable values, appended and read back in order.
class byte_buffer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T> || std::is_trivially_destructible_v<T>);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &value, sizeof(T));
  }
  /// Appends the values of `values` in one copy.
  template <class T>
  void put_all(std::span<const T> values) {
    static_assert(std::is_trivially_copyable_v<T> || std::is_trivially_destructible_v<T>);
    const std::size_t at = bytes_.size(), n = values.size() * sizeof(T);
    bytes_.resize(at + n);
    if (n > 0) std::memcpy(bytes_.data() + at, values.data(), n);
  }
  /// Reads `count` values in one copy (what put_all wrote).
  template <class T>
  std::vector<T> get_all(std::size_t count) {
    require(read_ + count * sizeof(T) <= bytes_.size(), "message of ", bytes_.size(),
            " bytes read past its end at byte ", read_);
    std::vector<T> values(count);
    if (count > 0)
      std::memcpy(static_cast<void*>(values.data()), bytes_.data() + read_, count * sizeof(T));
    read_ += count * sizeof(T);
    return values;
  }
  template <class T>
  T get() {
    T value;
    require(read_ + sizeof(T) <= bytes_.size(), "message of ", bytes_.size(),
            " bytes read past its end at byte ", read_);
    std::memcpy(static_cast<void*>(&value), bytes_.data() + read_, sizeof(T));
    read_ += sizeof(T);
    return value;
  }
  bool done() const { return read_ == bytes_.size(); }
  std::size_t size() const { return bytes_.size(); }
  std::vector<std::byte>& bytes() { return bytes_; }
  const std::vector<std::byte>& bytes() const { return bytes_; }
  void clear() {
    bytes_.clear();
    read_ = 0;
  }

 private:
  std::vector<std::byte> bytes_;
  std::size_t read_ = 0;
};

/// Traffic of this rank: messages and bytes it sent (the communication cost per step of
/// docs/mpi.md counts these).
struct traffic {
  long long messages = 0;
  long long bytes = 0;
};

class communicator {
 public:
  explicit communicator(MPI_Comm comm = MPI_COMM_WORLD) : comm_(comm) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }

  int rank() const { return rank_; }
  int size() const { return size_; }
  MPI_Comm native() const { return comm_; }
  const traffic& sent() const { return sent_; }

  bool any(bool local) const {
    int in = local ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, comm_);
    return out != 0;
  }
  double min(double local) const {
    double out = 0.0;
    MPI_Allreduce(&local, &out, 1, MPI_DOUBLE, MPI_MIN, comm_);
    return out;
  }
  double max(double local) const {
    double out = 0.0;
    MPI_Allreduce(&local, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
    return out;
  }
  /// Integer sums are exact, so their order does not matter.
  long long sum(long long local) const {
    long long out = 0;
    MPI_Allreduce(&local, &out, 1, MPI_LONG_LONG, MPI_SUM, comm_);
    return out;
  }
  void sum(std::span<long long> values) const {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_LONG_LONG,
                  MPI_SUM, comm_);
  }
  void min(std::span<double> values) const {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MIN,
                  comm_);
  }
  void max(std::span<double> values) const {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX,
                  comm_);
  }
  template <class T>
  void broadcast(T& value, int root = 0) const {
    MPI_Bcast(static_cast<void*>(&value), static_cast<int>(sizeof(T)), MPI_BYTE, root, comm_);
  }

  /// Every rank sends out[r] to rank r and receives in[r] from it (sizes first, then the
  /// bytes to and from the ranks that have any; a rank's own buffer is moved, not sent).
  void exchange(std::vector<byte_buffer>& out, std::vector<byte_buffer>& in) {
    require(static_cast<int>(out.size()) == size_, "exchange of ", out.size(), " buffers on ",
            size_, " ranks");
    std::vector<long long> send_size(static_cast<std::size_t>(size_)),
        recv_size(static_cast<std::size_t>(size_));
    for (int r = 0; r < size_; ++r) send_size[static_cast<std::size_t>(r)] = out[r].size();
    MPI_Alltoall(send_size.data(), 1, MPI_LONG_LONG, recv_size.data(), 1, MPI_LONG_LONG, comm_);
    in.assign(static_cast<std::size_t>(size_), byte_buffer{});
    std::vector<MPI_Request> requests;
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      const auto n = static_cast<std::size_t>(recv_size[static_cast<std::size_t>(r)]);
      if (n == 0) continue;
      in[r].bytes().resize(n);
      requests.emplace_back();
      MPI_Irecv(in[r].bytes().data(), count(n), MPI_BYTE, r, tag_, comm_, &requests.back());
    }
    for (int r = 0; r < size_; ++r) {
      if (r == rank_ || out[r].size() == 0) continue;
      requests.emplace_back();
      MPI_Isend(out[r].bytes().data(), count(out[r].size()), MPI_BYTE, r, tag_, comm_,
                &requests.back());
      ++sent_.messages;
      sent_.bytes += static_cast<long long>(out[r].size());
    }
    in[static_cast<std::size_t>(rank_)] = std::move(out[static_cast<std::size_t>(rank_)]);
    MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  }

  /// Sends out[k] to neighbours[k] and receives in[k] from it, whose size the receiver knows
  /// (in[k] is sized by the caller): the ghost update of every step.
  void exchange_known(std::span<const int> neighbours, std::vector<byte_buffer>& out,
                      std::vector<byte_buffer>& in) {
    std::vector<MPI_Request>& requests = requests_;  // kept: this runs every step
    requests.resize(2 * neighbours.size());
    std::size_t n = 0;
    for (std::size_t k = 0; k < neighbours.size(); ++k)
      if (in[k].size() > 0)
        MPI_Irecv(in[k].bytes().data(), count(in[k].size()), MPI_BYTE, neighbours[k], tag_ + 1,
                  comm_, &requests[n++]);
    for (std::size_t k = 0; k < neighbours.size(); ++k)
      if (out[k].size() > 0) {
        MPI_Isend(out[k].bytes().data(), count(out[k].size()), MPI_BYTE, neighbours[k], tag_ + 1,
                  comm_, &requests[n++]);
        ++sent_.messages;
        sent_.bytes += static_cast<long long>(out[k].size());
      }
    MPI_Waitall(static_cast<int>(n), requests.data(), MPI_STATUSES_IGNORE);
  }

  /// The buffers of all ranks on `root`, by rank (empty elsewhere).
  std::vector<byte_buffer> gather(const byte_buffer& mine, int root = 0) {
    long long n = static_cast<long long>(mine.size());
    std::vector<long long> sizes(static_cast<std::size_t>(size_));
    MPI_Gather(&n, 1, MPI_LONG_LONG, sizes.data(), 1, MPI_LONG_LONG, root, comm_);
    std::vector<byte_buffer> all;
    if (rank_ == root) {
      all.resize(static_cast<std::size_t>(size_));
      std::vector<MPI_Request> requests;
      for (int r = 0; r < size_; ++r) {
        if (r == root) {
          all[static_cast<std::size_t>(r)].bytes() = mine.bytes();
          continue;
        }
        all[static_cast<std::size_t>(r)].bytes().resize(
            static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)]));
        if (sizes[static_cast<std::size_t>(r)] == 0) continue;
        requests.emplace_back();
        MPI_Irecv(all[static_cast<std::size_t>(r)].bytes().data(),
                  count(static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)])), MPI_BYTE, r,
                  tag_ + 2, comm_, &requests.back());
      }
      MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
    } else if (n > 0) {
      MPI_Send(mine.bytes().data(), count(mine.size()), MPI_BYTE, root, tag_ + 2, comm_);
      ++sent_.messages;
      sent_.bytes += n;
    }
    return all;
  }

  /// The buffers of all ranks, one after another in rank order, on every rank.
  byte_buffer all_gather(const byte_buffer& mine) {
    byte_buffer all;
    all_gather(mine, all);
    return all;
  }
  /// all_gather into `all`, whose capacity is kept (an exchange of every step).
  void all_gather(const byte_buffer& mine, byte_buffer& all) {
    const int n = count(mine.size());
    std::vector<int>& sizes = gather_sizes_;
    std::vector<int>& at = gather_at_;
    sizes.resize(static_cast<std::size_t>(size_));
    at.resize(static_cast<std::size_t>(size_));
    MPI_Allgather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, comm_);
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      at[static_cast<std::size_t>(r)] = count(total);
      total += static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)]);
    }
    all.clear();
    all.bytes().resize(total);
    count(total);
    if (total > 0)
      MPI_Allgatherv(mine.bytes().data(), n, MPI_BYTE, all.bytes().data(), sizes.data(), at.data(),
                     MPI_BYTE, comm_);
    if (n > 0) {
      sent_.messages += size_ - 1;
      sent_.bytes += static_cast<long long>(n) * (size_ - 1);
    }
  }

  /// The bytes of `root` on every rank.
  void broadcast(byte_buffer& b, int root = 0) const {
    long long n = static_cast<long long>(b.size());
    MPI_Bcast(&n, 1, MPI_LONG_LONG, root, comm_);
    if (rank_ != root) {
      b.clear();
      b.bytes().resize(static_cast<std::size_t>(n));
    }
    if (n > 0)
      MPI_Bcast(b.bytes().data(), count(static_cast<std::size_t>(n)), MPI_BYTE, root, comm_);
  }

 private:
  static int count(std::size_t n) {
    require(n <= static_cast<std::size_t>(std::numeric_limits<int>::max()), "message of ", n,
            " bytes is larger than one MPI message holds");
    return static_cast<int>(n);
  }

  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
  static constexpr int tag_ = 7100;
  traffic sent_;
  std::vector<MPI_Request> requests_;
  std::vector<int> gather_sizes_, gather_at_;  // all_gather's, kept
};

}  // namespace bpcm::mpi
