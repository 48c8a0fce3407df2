// The consumer uses the umbrella header and one kernel, so that a broken include path,
// a missing Eigen dependency or an unusable install fails here.
#include <bpcm/bpcm.hpp>
#ifdef BPCM_HAS_CGAL
#include <bpcm/cgal.hpp>
#endif

#include <cstdio>

int main() {
  const auto hit = bpcm::particle_edge<2>({0.5, 0.4}, 0.5, {0.0, 0.0}, {1.0, 0.0});
  if (!hit || hit->gap > -0.09 || hit->gap < -0.11) return 1;
#ifdef BPCM_HAS_CGAL
  bpcm::cgal::polygon_domain square;
  square.outer = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto mesh = bpcm::cgal::mesh_polygon(square, {.max_edge = 0.25, .min_angle_deg = 25.0});
  if (mesh.cells.size() < 16) return 2;
  std::puts("consumer: ok (with cgal)");
#else
  std::puts("consumer: ok");
#endif
  return 0;
}
