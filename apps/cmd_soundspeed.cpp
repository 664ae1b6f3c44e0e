// `usbl soundspeed`: sound speed from temperature, salinity and depth or pressure.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/ocean/sound_speed.hpp>

#include <iomanip>
#include <iostream>
#include <memory>

namespace usbl::app {
namespace {

struct SoundSpeedOptions {
  std::string equation = "unesco";
  double temperature_c = 0.0;
  double salinity_ppt = 0.0;
  double depth_m = 0.0;
  double pressure_dbar = 0.0;
  double latitude_deg = 45.0;
  bool has_depth = false;
  bool has_pressure = false;
};

int run_soundspeed(const SoundSpeedOptions& o) {
  using namespace usbl::ocean;
  const auto equation = sound_speed_equation_from_string(o.equation);
  WaterColumnPoint point;
  point.temperature_c = o.temperature_c;
  point.salinity_ppt = o.salinity_ppt;
  point.latitude_deg = o.latitude_deg;
  if (o.has_depth) point.depth_m = o.depth_m;
  if (o.has_pressure) point.pressure_dbar = o.pressure_dbar;
  const double speed_mps = sound_speed_mps(*equation, point);
  if (const auto warning = outside_validity_range(*equation, point); warning && !console().quiet) {
    std::cerr << "usbl soundspeed: warning: " << *warning << "\n";
  }
  std::cout << std::fixed << std::setprecision(3) << speed_mps << "\n";
  return 0;
}

}  // namespace

void register_soundspeed(CLI::App& app, Action& action) {
  auto o = std::make_shared<SoundSpeedOptions>();
  auto* sub = app.add_subcommand("soundspeed", "Sound speed in sea water (m/s) from temperature, salinity and "
                                               "depth or pressure: Mackenzie 1981, UNESCO 1983, Del Grosso 1974");
  sub->add_option("--equation", o->equation, "mackenzie, unesco or delgrosso")
      ->check(CLI::IsMember({"mackenzie", "unesco", "delgrosso"}))
      ->capture_default_str();
  sub->add_option("--temperature-c", o->temperature_c, "temperature in degrees Celsius")->required();
  sub->add_option("--salinity-ppt", o->salinity_ppt, "salinity in parts per thousand")
      ->required()
      ->check(number_at_least_zero(true));
  auto* depth = sub->add_option("--depth-m", o->depth_m, "depth in metres")->check(number_at_least_zero(true));
  auto* pressure = sub->add_option("--pressure-dbar", o->pressure_dbar, "gauge pressure in decibar")
                       ->check(number_at_least_zero(true));
  depth->excludes(pressure);
  sub->add_option("--latitude-deg", o->latitude_deg, "latitude for the depth/pressure conversion (Saunders 1981)")
      ->check(CLI::Range(-90.0, 90.0))
      ->capture_default_str();
  add_console_flags(sub, false, false);
  sub->callback([o, depth, pressure, &action] {
    o->has_depth = depth->count() > 0;
    o->has_pressure = pressure->count() > 0;
    if (!o->has_depth && !o->has_pressure) {
      throw CLI::ValidationError("--depth-m/--pressure-dbar", "give one of --depth-m or --pressure-dbar");
    }
    action = [o] { return run_soundspeed(*o); };
  });
}

}  // namespace usbl::app
