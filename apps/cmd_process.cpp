// `usbl process`: a recording becomes one fix per ping and transponder
// (docs/front-end.md). Several recordings (files or folders) are processed by `--jobs N`
// threads from a shared queue, one fixes file per recording (docs/formats.md).
// Errors are one line on stderr naming the file; progress is shown for a single recording
// when stderr is a terminal or --progress is given.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/frontend/processing_plan.hpp>
#include <usbl/frontend/recording_jobs.hpp>
#include <usbl/frontend/resources.hpp>

#include <cstdint>
#include <iostream>
#include <memory>
#include <new>
#include <string>

namespace usbl::app {
namespace {

struct ProcessOptions {
  frontend::ProcessingRequest request;
  int jobs = 1;
  double max_memory_mb = 0.0;  ///< 0: frontend::default_max_memory_bytes()
};

/// Processes the one recording with progress; returns the summary line.
std::string process_one(const frontend::ProcessingPlan& plan, const std::string& config_path,
                        std::uint64_t max_memory_bytes) {
  const auto& job = plan.jobs.front();
  const bool show_progress = console().show_progress();
  int last_percent = -1;
  auto progress = [&](double fraction) {
    const int percent = static_cast<int>(fraction * 100.0);
    if (!show_progress || percent == last_percent) return;
    last_percent = percent;
    std::cerr << "\rusbl process: " << job.wav_path.string() << " " << percent << "%" << std::flush;
  };
  const auto result = frontend::process_recording_job(plan.config, config_path, plan.navigation_or_null(), job,
                                                      progress, max_memory_bytes);
  if (show_progress) std::cerr << "\n";
  print_warnings("process", result.warnings);
  return result.message;
}

int run_process(const ProcessOptions& o) {
  const char* const name = "usbl process: ";
  const std::uint64_t max_memory_bytes =
      o.max_memory_mb > 0.0 ? static_cast<std::uint64_t>(o.max_memory_mb * 1e6) : frontend::default_max_memory_bytes();
  const auto& config_path = o.request.config_path;
  try {
    const auto plan = frontend::plan_processing(o.request);
    print_warnings("process", plan.config.warnings);
    if (plan.single) {
      // The summary after the work: the prefix must not be printed before an error is known.
      const std::string summary = process_one(plan, config_path, max_memory_bytes);
      if (!console().quiet) std::cerr << name << summary << "\n";
      return 0;
    }
    const std::size_t failed = frontend::process_recording_jobs(
        plan.config, config_path, plan.navigation_or_null(), plan.jobs, static_cast<std::size_t>(o.jobs),
        max_memory_bytes, [&](const frontend::RecordingJobResult& r) {
          print_warnings("process", r.warnings);
          if (!console().quiet || !r.ok) std::cerr << name << r.message << "\n";
        });
    if (failed == 0) return 0;
    std::cerr << name << failed << " of " << plan.jobs.size() << " recordings failed\n";
  } catch (const UsageError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;  // main names the inputs
  } catch (const std::exception& e) {
    std::cerr << name << e.what() << "\n";
  }
  return 1;
}

}  // namespace

void register_process(CLI::App& app, Action& action) {
  auto options = std::make_shared<ProcessOptions>();
  auto* sub = app.add_subcommand("process", "Turn multichannel recordings into one fix per ping and transponder");
  sub->add_option("--config", options->request.config_path, "system configuration (YAML)")->required();
  sub->add_option("--wav", options->request.wav_paths,
                  "recording(s), one channel per array element (any libsndfile format), or folders of "
                  ".wav/.w64/.rf64/.flac files; repeat or list several")
      ->required();
  sub->add_option("--nav", options->request.nav_path,
                  "navigation (ENU or geodetic CSV, NMEA log): adds east_m,north_m,up_m to every fix");
  sub->add_option("--out", options->request.out_path,
                  "fixes CSV to write (atomically); with several recordings or a folder, the output folder "
                  "(one <stem>.fixes.csv per recording)")
      ->required();
  sub->add_option("--max-memory", options->max_memory_mb,
                  "front-end memory limit in MB, checked from the configuration before any work (default: half "
                  "the physical memory)")
      ->check(number_at_least_zero(false));
  sub->add_option("--jobs", options->jobs, "recordings processed at once (threads)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  sub->add_option("--threads", options->request.threads_per_recording,
                  "threads on each recording (overlapping time ranges; the same fixes for any count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  add_console_flags(sub, true, true);
  sub->callback([options, &action] {
    options->request.key_policy = console().key_policy();
    action = [options] { return run_process(*options); };
  });
}

}  // namespace usbl::app
