// Any bytes given to the reference-track reader yield a track or an InputError.
#include <usbl/core/errors.hpp>
#include <usbl/io/reference_track.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    // With an origin and a start time, so the geodetic and UTC forms are reached too.
    const usbl::io::TrackContext context{usbl::io::LocalFrame({43.0, 5.0, 0.0}),
                                         usbl::io::parse_utc("2026-01-01T00:00:00Z")};
    const auto track = usbl::io::read_reference_track(in, "fuzz_track.csv", context);
    const double span_s = track.path.last_time_s() - track.path.first_time_s();
    for (int k = -1; k <= 9; ++k) (void)track.path.pose_at(track.path.first_time_s() + span_s * k / 8.0);
  } catch (const usbl::core::InputError&) {
  }
  return 0;
}
