// `usbl import`: a commercial USBL's fix log ($PSIMSSB, EvoLogics USBLLONG) becomes a fixes
// file in the array frame, and survey navigation (NMEA, geodetic CSV) the ENU navigation CSV,
// so `usbl calibrate` works on both; docs/survey.md.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/io/recording_time.hpp>
#include <usbl/io/survey_navigation.hpp>
#include <usbl/io/vendor_logs.hpp>

#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace usbl::app {
namespace {

struct ImportOptions {
  std::string config_path;
  std::string format;
  std::string in_path;
  std::string nav_path;
  std::string wav_path;
  std::string out_path;
  double clock_offset_s = 0.0;
};

void print_remarks(const char* name, std::size_t bad, const std::vector<std::string>& examples,
                   const std::vector<std::string>& notes) {
  if (console().quiet) return;
  if (bad > 0) std::cerr << name << bad << " bad lines refused, e.g. " << examples.front() << "\n";
  for (const auto& note : notes) std::cerr << name << note << "\n";
}

int run_import(const ImportOptions& o) {
  const char* const name = "usbl import: ";
  try {
    const io::SystemConfig config = io::load_system_config(o.config_path, console().key_policy());
    print_warnings("import", config.warnings);
    io::NavigationContext context = io::NavigationContext::from_config(config);
    if (!context.start_utc && !o.wav_path.empty()) context.start_utc = io::recording_start_utc(config, o.wav_path);
    if (o.format == "nav") {
      const auto nav = io::read_survey_navigation(o.in_path, context);
      io::write_navigation_csv(o.out_path, nav.navigation.records());
      print_remarks(name, nav.bad_sentences, nav.bad_examples, nav.notes);
      if (console().quiet) return 0;
      for (const auto& gap : nav.gaps) std::cerr << name << "gap: " << gap << "\n";
      std::cerr << name << "wrote " << nav.navigation.records().size() << " navigation records from the "
                << io::to_string(nav.format) << " to " << o.out_path << "\n";
      return 0;
    }
    const auto format = io::vendor_log_format_from_string(o.format);
    if (!format) throw std::runtime_error("--format must be psimssb, usbllong or nav, got '" + o.format + "'");
    std::optional<io::SurveyNavigation> nav;
    if (!o.nav_path.empty()) nav = io::read_survey_navigation(o.nav_path, context);
    io::VendorLogOptions options;
    options.format = *format;
    options.start_utc = context.start_utc;
    options.device_clock_offset_s = o.clock_offset_s;
    const auto result = io::read_vendor_log(o.in_path, options, config, nav ? &nav->navigation : nullptr);
    io::write_fixes_csv(o.out_path, result.fixes);
    print_remarks(name, result.bad_lines, result.bad_examples, result.notes);
    if (!console().quiet)
      std::cerr << name << "wrote " << result.fixes.size() << " fixes to " << o.out_path << " (" << result.compensated
                << " with the attitude compensation undone, " << result.no_navigation << " without navigation)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << name << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void register_import(CLI::App& app, Action& action) {
  auto options = std::make_shared<ImportOptions>();
  auto* sub = app.add_subcommand(
      "import", "Turn a commercial USBL log into a fixes file, or survey navigation into the ENU navigation CSV");
  sub->add_option("--format", options->format,
                  "psimssb (Kongsberg) | usbllong (EvoLogics) | nav (NMEA log or geodetic/UTC CSV)")
      ->required();
  sub->add_option("--in", options->in_path, "the log to read")->required();
  sub->add_option("--config", options->config_path,
                  "system configuration: transponder ids, the installation the USBL used, geodesy, start_utc")
      ->required();
  sub->add_option("--out", options->out_path, "fixes CSV (or navigation CSV with --format nav) to write")->required();
  sub->add_option("--nav", options->nav_path, "navigation, to undo the attitude compensation of $PSIMSSB H/N fixes");
  sub->add_option("--wav", options->wav_path, "recording whose BWF time reference dates the log (no start_utc)");
  sub->add_option("--clock-offset-s", options->clock_offset_s,
                  "usbllong: recording time = device measurement time + this (s), default 0");
  add_console_flags(sub, false, true);
  sub->callback([options, &action] { action = [options] { return run_import(*options); }; });
}

}  // namespace usbl::app
