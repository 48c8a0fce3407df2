// Writes a small valid checkpoint (a block, particles, a bond) as the seed of the checkpoint
// fuzzer's corpus: `seed_checkpoint <file>`.
#include <bpcm/block.hpp>
#include <bpcm/io/checkpoint.hpp>
#include <bpcm/law.hpp>
#include <bpcm/mesh/structured.hpp>

namespace {
struct fuzz_config {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::mohr_coulomb_softening;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
};
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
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
  write_checkpoint(m, argv[1]);
  return 0;
}
