// Prints everything SyntheticScenario::generate returns (configuration, navigation, fixes,
// outlier flags) in hexadecimal floating point for five scenarios that between them take every
// branch (outliers of both kinds, the navigation grid, unsurveyed transponders with a range
// scale, a sideways mounting with degenerate fixes), so a refactoring of the generator can show
// with cmp that it changed no bit:
//   build/tools/synthetic_dump > before.txt   (old build)
//   build/tools/synthetic_dump > after.txt    (new build); cmp before.txt after.txt
#include <usbl/calibration/synthetic.hpp>
#include <usbl/positioning/frames.hpp>

#include <cstdint>
#include <cstdio>

namespace {

using usbl::calibration::SyntheticScenario;
using usbl::calibration::SyntheticScenarioConfig;

Eigen::Vector3d p_array_or_minus_one(const usbl::positioning::Fix& f) {
  return f.p_array_m.value_or(Eigen::Vector3d::Constant(-1.0));
}

void dump(const SyntheticScenarioConfig& c, std::uint64_t seed) {
  const auto d = SyntheticScenario(c).generate(seed);
  std::printf("config %a %zu\n", d.config.sound_speed_mps, d.config.transponders.size());
  for (Eigen::Index i = 0; i < d.config.elements_array_m.size(); ++i) {
    std::printf("%a ", d.config.elements_array_m.data()[i]);
  }
  std::printf("\n");
  for (const auto& t : d.config.transponders) {
    std::printf("T %s %a %a %a %a %d\n", t.id.c_str(), t.reply.f_start_hz, t.reply.f_end_hz, t.reply.duration_s,
                t.turnaround_s, t.position_local_m ? 1 : 0);
  }
  std::printf("pings %a %a\n", d.config.pings.first_s, d.config.pings.interval_s);
  for (const auto& r : d.navigation) {
    std::printf("N %a %a %a %a %a %a %a\n", r.time_s, r.origin_local_m.x(), r.origin_local_m.y(), r.origin_local_m.z(),
                r.heading_deg, r.pitch_deg, r.roll_deg);
  }
  for (std::size_t i = 0; i < d.fixes.size(); ++i) {
    const auto& f = d.fixes[i];
    const Eigen::Vector3d p = p_array_or_minus_one(f);
    std::printf("F %d %s %d %a %a %a %a %a %a %a %a %a %d\n", f.ping, f.transponder.c_str(), static_cast<int>(f.status),
                f.t_tx_s, f.t_rx_s.value_or(-1.0), f.snr_db.value_or(-1.0), f.slant_range_m.value_or(-1.0),
                f.cos_x.value_or(-1.0), f.cos_y.value_or(-1.0), p.x(), p.y(), p.z(), d.outlier[i] ? 1 : 0);
  }
}

}  // namespace

int main() {
  SyntheticScenarioConfig c;
  c.pings = 400;
  dump(c, 1);
  auto outliers = c;
  outliers.outlier_fraction = 0.3;
  dump(outliers, 7);
  auto grid = c;
  grid.navigation_record_interval_s = 0.2;
  grid.outlier_fraction = 0.1;
  dump(grid, 11);
  auto unsurveyed = c;
  unsurveyed.surveyed = false;
  unsurveyed.range_scale = 1.001;
  dump(unsurveyed, 3000);
  auto sideways = c;
  sideways.mounting.preset = "sideways_starboard";
  sideways.mounting.nominal = *usbl::positioning::mounting_preset("sideways_starboard");
  sideways.transponders_local_m = {{0.0, 0.0, -10.0}, {30.0, 5.0, -3.0}, {-50.0, 20.0, -2.0}};
  sideways.track_min_radius_m = 0.0;
  sideways.track_max_radius_m = 300.0;
  sideways.ping_interval_s = 0.5;
  dump(sideways, 5);
  return 0;
}
