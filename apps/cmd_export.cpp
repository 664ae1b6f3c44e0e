// `usbl export`: ok fixes out to survey software ($PSIMSSB, $GPGGA, GeoJSON); docs/survey.md.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/recording_time.hpp>
#include <usbl/io/survey_export.hpp>
#include <usbl/io/survey_navigation.hpp>

#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace usbl::app {
namespace {

struct ExportOptions {
  std::string config_path;
  std::string fixes_path;
  std::string nav_path;
  std::string wav_path;
  std::string format;
  std::string out_path;
  int time_decimals = 3;
};

int run_export(const ExportOptions& o) {
  const char* const name = "usbl export: ";
  try {
    const auto format = io::export_format_from_string(o.format);
    if (!format) throw std::runtime_error("--format must be psimssb, gga or geojson, got '" + o.format + "'");
    const io::SystemConfig config = io::load_system_config(o.config_path, console().key_policy());
    print_warnings("export", config.warnings);
    io::NavigationContext context = io::NavigationContext::from_config(config);
    if (!context.start_utc && !o.wav_path.empty()) context.start_utc = io::recording_start_utc(config, o.wav_path);
    std::optional<io::SurveyNavigation> nav;
    if (!o.nav_path.empty()) nav = io::read_survey_navigation(o.nav_path, context);
    const auto fixes = io::read_fixes_csv(o.fixes_path);
    const auto summary = io::export_fixes(o.out_path, *format, config, fixes, nav ? &nav->navigation : nullptr,
                                          context.start_utc, o.fixes_path, o.time_decimals);
    if (!console().quiet)
      std::cerr << name << "wrote " << summary.written << " " << o.format << " records to " << o.out_path << " ("
                << summary.not_ok << " fixes not ok, " << summary.skipped << " ok fixes without navigation)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << name << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void register_export(CLI::App& app, Action& action) {
  auto options = std::make_shared<ExportOptions>();
  auto* sub = app.add_subcommand("export", "Write ok fixes for survey software: $PSIMSSB, $GPGGA or GeoJSON");
  sub->add_option("--config", options->config_path, "system configuration (YAML, with geodesy/recording keys)")
      ->required();
  sub->add_option("--fixes", options->fixes_path, "fixes CSV from usbl process or usbl import")->required();
  sub->add_option("--format", options->format, "psimssb | gga | geojson")->required();
  sub->add_option("--out", options->out_path, "file to write (atomically)")->required();
  sub->add_option("--nav", options->nav_path,
                  "navigation (ENU or geodetic CSV, NMEA log): needed by psimssb, adds the vessel track to geojson");
  sub->add_option("--wav", options->wav_path, "recording whose BWF time reference dates the fixes (no start_utc)");
  sub->add_option("--time-decimals", options->time_decimals,
                  "digits of the second in NMEA times (0-6), default 3; 6 keeps fast turns exact on re-import")
      ->check(CLI::Range(0, 6));
  add_console_flags(sub, false, true);
  sub->callback([options, &action] { action = [options] { return run_export(*options); }; });
}

}  // namespace usbl::app
