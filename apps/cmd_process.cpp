// `usbl process`: a recording becomes one fix per ping and transponder
// (docs/front-end.md). Several recordings (files or folders) are processed by `--jobs N`
// threads from a shared queue, one fixes file per recording (docs/formats.md).
// Errors are one line on stderr naming the file; progress is shown for a single recording
// when stderr is a terminal or --progress is given.
#include "cli_support.hpp"
#include "commands.hpp"

#include <usbl/core/atomic_file.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/recording_jobs.hpp>
#include <usbl/frontend/resources.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/io/recording_time.hpp>
#include <usbl/io/survey_navigation.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <new>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace usbl::app {
namespace {

struct ProcessOptions {
  std::string config_path;
  std::vector<std::string> wav_paths;
  std::string nav_path;
  std::string out_path;
  int jobs = 1;
  int threads = 1;
  double max_memory_mb = 0.0;  ///< 0: frontend::default_max_memory_bytes()
};

using Job = frontend::RecordingJob;

/// With one recording file `--out` is the fixes file (the original form); otherwise it is
/// a folder and recording `<dir>/<stem>.<ext>` gives `<out>/<stem>.fixes.csv`.
std::vector<Job> plan_jobs(const ProcessOptions& o) {
  const bool single = o.wav_paths.size() == 1 && !std::filesystem::is_directory(o.wav_paths.front());
  if (single) {
    check_output_file("--out", o.out_path);
    return {Job{o.wav_paths.front(), o.out_path, static_cast<std::size_t>(o.threads)}};
  }
  const std::filesystem::path out_dir(o.out_path);
  for (const auto& wav : o.wav_paths) {
    // A forgotten --nav leaves the navigation file among the recordings.
    if (!std::filesystem::is_directory(wav) && !frontend::is_recording_file_name(wav)) {
      throw UsageError("--wav " + wav + " is not a recording (.wav/.w64/.rf64/.flac)" +
                       (std::filesystem::path(wav).extension() == ".csv" ? "; did you forget --nav before it?" : ""));
    }
  }
  if (out_dir.has_extension() && !std::filesystem::is_directory(out_dir)) {
    throw UsageError("--out " + o.out_path + " looks like a file name, but several recordings need an output folder");
  }
  check_output_folder("--out", out_dir);
  std::vector<Job> jobs;
  std::map<std::string, std::filesystem::path> by_output;
  for (const auto& wav : frontend::expand_recording_inputs(o.wav_paths)) {
    const std::string output_name = wav.stem().string() + ".fixes.csv";
    const auto [it, inserted] = by_output.emplace(output_name, wav);
    if (!inserted) {
      throw std::runtime_error(wav.string() + " and " + it->second.string() + " would both write " +
                               (out_dir / output_name).string());
    }
    jobs.push_back(Job{wav, out_dir / output_name, static_cast<std::size_t>(o.threads)});
  }
  return jobs;
}

/// Processes one recording with progress; returns the summary line.
std::string process_one(const io::SystemConfig& config, const std::string& config_path,
                        const positioning::Navigation* navigation, const Job& job, bool show_progress,
                        std::uint64_t max_memory_bytes) {
  int last_percent = -1;
  auto progress = [&](double fraction) {
    const int percent = static_cast<int>(fraction * 100.0);
    if (!show_progress || percent == last_percent) return;
    last_percent = percent;
    std::cerr << "\rusbl process: " << job.wav_path.string() << " " << percent << "%" << std::flush;
  };
  const auto result = frontend::process_recording_job(config, config_path, navigation, job, progress, max_memory_bytes);
  if (show_progress) std::cerr << "\n";
  for (const auto& w : result.warnings) std::cerr << "usbl process: warning: " << w << "\n";
  return result.message;
}

/// No output may overwrite an input of the run (the recording, navigation, configuration).
void check_process_paths(const ProcessOptions& o, const io::SystemConfig& config, const std::vector<Job>& jobs) {
  std::vector<core::NamedPath> inputs{{"--config", o.config_path}, {"--nav", o.nav_path}};
  const auto config_dir = std::filesystem::path(o.config_path).parent_path();
  if (!config.pings.times_csv.empty()) inputs.emplace_back("pings.times_csv", config_dir / config.pings.times_csv);
  if (config.sound_velocity)
    inputs.emplace_back("sound_velocity.profile_csv", config_dir / config.sound_velocity->profile_csv);
  for (const auto& t : config.transponders) {
    if (!t.track_csv.empty()) inputs.emplace_back(t.id + " track_csv", config_dir / t.track_csv);
  }
  std::vector<core::NamedPath> outputs;
  for (const auto& job : jobs) {
    inputs.emplace_back("recording", job.wav_path);
    outputs.emplace_back("--out", job.out_path);
  }
  core::check_output_paths(inputs, outputs);
}

int run_process(const ProcessOptions& o) {
  const char* const name = "usbl process: ";
  const std::uint64_t max_memory_bytes =
      o.max_memory_mb > 0.0 ? static_cast<std::uint64_t>(o.max_memory_mb * 1e6) : frontend::default_max_memory_bytes();
  std::vector<Job> jobs;
  std::optional<io::SystemConfig> config;
  std::optional<positioning::Navigation> navigation;
  try {
    jobs = plan_jobs(o);  // outputs first: no work that cannot be written
    config = io::load_system_config(o.config_path, console().key_policy());
    if (!console().quiet) {
      for (const auto& warning : config->warnings) std::cerr << name << "warning: " << warning << "\n";
    }
    if (!o.nav_path.empty()) {
      // Survey navigation (geodetic, UTC, NMEA) is put on the first recording's clock.
      io::NavigationContext context = io::NavigationContext::from_config(*config);
      if (!context.start_utc && !std::filesystem::is_directory(o.wav_paths.front())) {
        try {
          context.start_utc = io::recording_start_utc(*config, o.wav_paths.front());
        } catch (const dsp::WavError&) {
          // An unreadable recording is reported, with its usual message, when it is processed.
        }
      }
      navigation = io::read_survey_navigation(o.nav_path, context).navigation;
    }
    if (config->sound_velocity && !config->sound_velocity->array_depth_m && o.nav_path.empty()) {
      throw std::runtime_error(o.config_path +
                               ": sound_velocity: without array_depth_m the array depth comes from the navigation; "
                               "give --nav or sound_velocity.array_depth_m");
    }
    check_process_paths(o, *config, jobs);
    if (jobs.size() > 1 || std::filesystem::is_directory(o.wav_paths.front())) {
      std::filesystem::create_directories(o.out_path);
    }
  } catch (const UsageError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;  // main names the inputs
  } catch (const std::exception& e) {
    std::cerr << name << e.what() << "\n";
    return 1;
  }
  if (jobs.size() == 1 && o.wav_paths.size() == 1 && !std::filesystem::is_directory(o.wav_paths.front())) {
    // The original single-recording form: same messages, progress on a terminal.
    try {
      const bool show_progress = console().show_progress();
      // The summary first: the prefix must not be printed before an error is known.
      const std::string summary = process_one(*config, o.config_path, navigation ? &*navigation : nullptr, jobs.front(),
                                              show_progress, max_memory_bytes);
      if (!console().quiet) std::cerr << name << summary << "\n";
      return 0;
    } catch (const std::bad_alloc&) {
      throw;  // main names the inputs
    } catch (const std::exception& e) {
      std::cerr << name << e.what() << "\n";
      return 1;
    }
  }
  const std::size_t failed = frontend::process_recording_jobs(
      *config, o.config_path, navigation ? &*navigation : nullptr, jobs, static_cast<std::size_t>(o.jobs),
      max_memory_bytes, [&](const frontend::RecordingJobResult& r) {
        for (const auto& w : r.warnings) std::cerr << name << "warning: " << w << "\n";
        if (!console().quiet || !r.ok) std::cerr << name << r.message << "\n";
      });
  if (failed > 0) {
    std::cerr << name << failed << " of " << jobs.size() << " recordings failed\n";
    return 1;
  }
  return 0;
}

}  // namespace

void register_process(CLI::App& app, Action& action) {
  auto options = std::make_shared<ProcessOptions>();
  auto* sub = app.add_subcommand("process", "Turn multichannel recordings into one fix per ping and transponder");
  sub->add_option("--config", options->config_path, "system configuration (YAML)")->required();
  sub->add_option("--wav", options->wav_paths,
                  "recording(s), one channel per array element (any libsndfile format), or folders of "
                  ".wav/.w64/.rf64/.flac files; repeat or list several")
      ->required();
  sub->add_option("--nav", options->nav_path,
                  "navigation (ENU or geodetic CSV, NMEA log): adds east_m,north_m,up_m to every fix");
  sub->add_option("--out", options->out_path,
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
  sub->add_option("--threads", options->threads,
                  "threads on each recording (overlapping time ranges; the same fixes for any count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  add_console_flags(sub, true, true);
  sub->callback([options, &action] { action = [options] { return run_process(*options); }; });
}

}  // namespace usbl::app
