// The consumer uses the umbrella header and one kernel, so that a broken include path,
// a missing Eigen dependency or an unusable install fails here.
#include <bpcm/bpcm.hpp>
#ifdef BPCM_HAS_CGAL
#include <bpcm/cgal.hpp>
#endif
#ifdef BPCM_HAS_MPI
#include <bpcm/mpi.hpp>
#endif

#include <cstdio>

int main(int argc, char** argv) {
#ifdef BPCM_HAS_MPI
  // One rank (a singleton MPI run): the whole scene is its own.
  bpcm::mpi::environment mpi(argc, argv);
  bpcm::dem_system<2, bpcm::linear_spring_dashpot> whole;
  whole.set_contact(0, 0, bpcm::linear_spring_dashpot::params(1e5, 2e4, 0.0, 0.0, 0.5));
  whole.particles.add({0.0, 0.0}, 0.5, 1.0);
  whole.set_time_step(1e-4, true);
  bpcm::mpi::distributed_dem<2, bpcm::linear_spring_dashpot> sys(bpcm::mpi::communicator{},
                                                                 std::move(whole));
  if (sys.owned_count() != 1) return 3;
  std::puts("consumer: ok (with mpi)");
  return 0;
#else
  (void)argc, (void)argv;
#endif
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
