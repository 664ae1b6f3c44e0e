// Any text given to the configuration parser yields a configuration or an InputError.
#include <usbl/positioning/config.hpp>
#include <usbl/positioning/navigation.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto config = usbl::positioning::parse_system_config(text, "fuzz.yaml", "/nonexistent");
    // What was accepted must survive a write/read round trip.
    (void)usbl::positioning::parse_system_config(usbl::positioning::system_config_to_yaml(config), "round.yaml");
  } catch (const usbl::positioning::InputError&) {
    // expected for bad input; any other exception type escapes and is reported as a crash
  }
  return 0;
}
