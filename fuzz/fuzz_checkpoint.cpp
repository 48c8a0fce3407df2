// libFuzzer target: restoring a checkpoint from arbitrary bytes succeeds or throws bpcm::error.
// The checksum stops almost every mutation early, so the input is also tried with its checksum
// recomputed ("resealed"): that drives the fuzzer into the payload checks (counts, ranges,
// consistency of the stores) behind it.
#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace {
struct fuzz_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::mohr_coulomb_softening;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};

void try_restore(const std::vector<unsigned char>& bytes) {
  bpcm::model<fuzz_config> m;
  try {
    bpcm::restore_checkpoint(m, bytes, "fuzz.bpcm");
  } catch (const bpcm::error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<unsigned char> bytes(data, data + size);
  try_restore(bytes);
  if (size >= bpcm::checkpoint_header_size + 8) {
    std::uint64_t payload = size - bpcm::checkpoint_header_size - 8;
    std::memcpy(bytes.data() + 24, &payload, sizeof payload);
    const std::uint64_t sum = bpcm::detail::fnv1a(
        std::span<const unsigned char>(bytes.data(), bpcm::checkpoint_header_size + payload));
    std::memcpy(bytes.data() + bpcm::checkpoint_header_size + payload, &sum, sizeof sum);
    try_restore(bytes);
  }
  return 0;
}
