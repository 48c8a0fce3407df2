// libFuzzer target: the LAMMPS data reader accepts a file or throws bpcm::error, for any bytes.
#include <bpcm/io/lammps_data.hpp>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)bpcm::read_lammps_data(in, "fuzz.data");
  } catch (const bpcm::error&) {
  }
  return 0;
}
