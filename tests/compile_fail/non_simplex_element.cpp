// expect: bpcm: Config::element must be a straight-sided simplex
// An element that is not a linear simplex (here a four-node quadrilateral) is refused by name:
// facets, block contacts and replacement are written for nodes == dim + 1.
#include <bpcm/core/config.hpp>

struct quad4 {
  static constexpr int dim = 2;
  static constexpr int nodes = 4;
  static constexpr const char* name = "quad4";
  using coordinates = std::array<Eigen::Vector2d, 4>;
  static double signed_measure(const coordinates&) { return 1.0; }
  static Eigen::Matrix<double, 2, 4> shape_gradients(const coordinates&) {
    return Eigen::Matrix<double, 2, 4>::Zero();
  }
};

struct quad_config {
  static constexpr int dim = 2;
  using element = quad4;
};

static_assert(bpcm::check_config<quad_config>());

int main() {
  return 0;
}
