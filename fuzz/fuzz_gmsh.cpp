// libFuzzer target: the Gmsh .msh reader must accept a mesh or throw bpcm::error, for any bytes:
// never crash, hang, read out of bounds or trip a sanitizer.
#include <bpcm/io/gmsh_reader.hpp>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int d : {2, 3}) {
    std::istringstream in(text);
    try {
      if (d == 2) {
        (void)bpcm::read_gmsh<2>(in, "fuzz.msh");
      } else {
        (void)bpcm::read_gmsh<3>(in, "fuzz.msh");
      }
    } catch (const bpcm::error&) {
    }
  }
  return 0;
}
