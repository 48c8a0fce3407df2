// expect: bpcm: the dimension must be 2 or 3
// Dimension traits exist for 2 and 3 only.
#include <bpcm/core/dimension.hpp>

int main() {
  bpcm::dimension<4> d;
  (void)d;
  return 0;
}
