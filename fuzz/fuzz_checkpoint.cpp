// libFuzzer target: restoring a checkpoint from arbitrary bytes succeeds or throws bpcm::error.
// The checksum stops almost every mutation early, so the input is also tried with its checksum
// recomputed ("resealed"): that drives the fuzzer into the payload checks (counts, ranges,
// consistency of the stores, the extras records) behind it.
//
// With BPCM_FUZZ_WRITE_SEED=<file> in the environment the program instead writes a small valid
// checkpoint of this build (a block, bonded particles, extras) there and exits: the corpus seed,
// made by the fuzz target itself so that the fuzz build has no other translation unit.
#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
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
  bpcm::checkpoint_extras extras;
  try {
    bpcm::restore_checkpoint(m, bytes, "fuzz.bpcm", &extras);
  } catch (const bpcm::error&) {
  }
}

void write_seed(const char* path) {
  using namespace bpcm;
  model<fuzz_config> m;
  mohr_coulomb_softening::properties p;
  p.elastic = elastic_moduli::from_young_poisson(1e8, 0.25);
  p.cohesion = 1e5;
  p.tension = 1e4;
  p.friction_deg = 30;
  m.add_block(structured_rectangle(vec<2>(0, 0), vec<2>(1, 1), 1, 1),
              {2500.0, mohr_coulomb_softening::params(p)}, 0);
  contact_material c;
  c.young = 1e8;
  c.friction_deg = 30;
  c.tensile = 1e4;
  c.cohesion = 1e4;
  m.set_contact(0, 0, brittle_mohr_coulomb::from(c));
  m.add_particle(vec<2>(0.5, 1.09), 0.1, 2500.0, 0);
  m.add_particle(vec<2>(0.7, 1.09), 0.1, 2500.0, 0);
  m.bond(0, 1);
  m.set_gravity(vec<2>(0, -9.81));
  m.step();
  m.step();
  checkpoint_extras extras;
  extras.put("frame_times", std::vector<double>{0.0, m.time});
  extras.put("mass_initial", m.total_mass());
  write_checkpoint(m, path, &extras);
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("BPCM_FUZZ_WRITE_SEED")) {
    try {
      write_seed(seed);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      std::exit(2);
    }
    std::exit(0);
  }
  return 0;
}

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
