// expect: bpcm: Config::block_law does not model bpcm::block_law
// A configuration whose block law lacks the required interface must be rejected at compile
// time with a readable message, not a deep template error.
#include <bpcm/core/config.hpp>

struct not_a_law {
  struct params {};
  struct state {};
};

struct fake_element {
  static constexpr int dim = 2;
  static constexpr int nodes = 3;
  static constexpr const char* name = "fake_element";
  using coordinates = std::array<Eigen::Vector2d, 3>;
  static double signed_measure(const coordinates&) { return 1.0; }
  static Eigen::Matrix<double, 2, 3> shape_gradients(const coordinates&) {
    return Eigen::Matrix<double, 2, 3>::Zero();
  }
};

struct wrong_config {
  static constexpr int dim = 2;
  using element = fake_element;
  using block_law = not_a_law;
};

static_assert(bpcm::check_config<wrong_config>());

int main() {
  return 0;
}
