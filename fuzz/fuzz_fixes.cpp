// Any bytes given to the fixes CSV reader yield fixes or an InputError.
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    (void)usbl::positioning::read_fixes_csv(in, "fuzz_fixes.csv");
  } catch (const usbl::positioning::InputError&) {
  }
  return 0;
}
