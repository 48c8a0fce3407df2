// expect: bpcm: model::bond needs a contact law that can bond
// Bonding is an optional capability of a contact law (contact_law_traits::bondable): asking a
// model whose law has no bonds for one is refused with a readable message.
#include <bpcm/block.hpp>
#include <bpcm/couple.hpp>
#include <bpcm/law.hpp>
#include <bpcm/solve/model.hpp>

struct frictional_model {
  static constexpr int dim = 2;
  using element = bpcm::tri3;
  using block_law = bpcm::linear_elastic;
  using contact_law = bpcm::linear_spring_dashpot;
  using generation = bpcm::single_particle;
};

int main() {
  bpcm::model<frictional_model> m;
  m.bond(0, 1);
  return 0;
}
