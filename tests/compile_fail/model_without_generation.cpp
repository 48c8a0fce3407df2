// expect: bpcm: the Config must name its generation strategy
// model<Config> checks its configuration role by role: a missing generation strategy is named.
#include <bpcm/block.hpp>
#include <bpcm/law.hpp>
#include <bpcm/solve/model.hpp>

struct no_generation {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::brittle_mohr_coulomb;
};

int main() {
  bpcm::model<no_generation> m;
  (void)m;
  return 0;
}
