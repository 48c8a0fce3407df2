// The consumer uses the umbrella header and one kernel, so that a broken include path,
// a missing Eigen dependency or an unusable install fails here.
#include <bpcm/bpcm.hpp>

#include <cstdio>

int main() {
  const auto hit = bpcm::particle_edge<2>({0.5, 0.4}, 0.5, {0.0, 0.0}, {1.0, 0.0});
  if (!hit || hit->gap > -0.09 || hit->gap < -0.11) return 1;
#ifdef BPCM_HAS_CGAL
  std::puts("consumer: ok (with cgal)");
#else
  std::puts("consumer: ok");
#endif
  return 0;
}
