// expect: bpcm: Config::criterion does not model bpcm::replacement_criterion
// A replacement criterion must say `failed(element_condition)`; one that does not is named.
#include <bpcm/block.hpp>
#include <bpcm/couple.hpp>
#include <bpcm/law.hpp>
#include <bpcm/solve/model.hpp>

struct never {
  static bool fails() { return false; }
};

struct bad_criterion_model {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
  using generation = bpcm::single_particle;
  using criterion = never;
};

int main() {
  bpcm::model<bad_criterion_model> m;
  (void)m;
  return 0;
}
