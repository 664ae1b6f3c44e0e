#include <usbl/core/atomic_file.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/output_checks.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/processing_plan.hpp>
#include <usbl/io/recording_time.hpp>
#include <usbl/io/survey_navigation.hpp>

#include <filesystem>
#include <map>
#include <stdexcept>

namespace usbl::frontend {
namespace {

namespace fs = std::filesystem;

bool is_single(const std::vector<std::string>& wav_paths) {
  return wav_paths.size() == 1 && !fs::is_directory(wav_paths.front());
}

/// No output may overwrite an input of the run (the recording, navigation, configuration).
void check_paths(const ProcessingRequest& r, const io::SystemConfig& config, const std::vector<RecordingJob>& jobs) {
  std::vector<core::NamedPath> inputs{{"--config", r.config_path}, {"--nav", r.nav_path}};
  const auto config_dir = fs::path(r.config_path).parent_path();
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

}  // namespace

std::vector<RecordingJob> plan_recording_jobs(const std::vector<std::string>& wav_paths, const std::string& out_path) {
  if (is_single(wav_paths)) {
    core::check_output_file("--out", out_path);
    return {RecordingJob{wav_paths.front(), out_path}};
  }
  const fs::path out_dir(out_path);
  for (const auto& wav : wav_paths) {
    // A forgotten --nav leaves the navigation file among the recordings.
    if (!fs::is_directory(wav) && !is_recording_file_name(wav)) {
      throw core::UsageError("--wav " + wav + " is not a recording (.wav/.w64/.rf64/.flac)" +
                             (fs::path(wav).extension() == ".csv" ? "; did you forget --nav before it?" : ""));
    }
  }
  if (out_dir.has_extension() && !fs::is_directory(out_dir)) {
    throw core::UsageError("--out " + out_path +
                           " looks like a file name, but several recordings need an output folder");
  }
  core::check_output_folder("--out", out_dir);
  std::vector<RecordingJob> jobs;
  std::map<std::string, fs::path> by_output;
  for (const auto& wav : expand_recording_inputs(wav_paths)) {
    const std::string output_name = wav.stem().string() + ".fixes.csv";
    const auto [it, inserted] = by_output.emplace(output_name, wav);
    if (!inserted) {
      throw std::runtime_error(wav.string() + " and " + it->second.string() + " would both write " +
                               (out_dir / output_name).string());
    }
    jobs.push_back(RecordingJob{wav, out_dir / output_name});
  }
  return jobs;
}

ProcessingPlan plan_processing(const ProcessingRequest& r) {
  ProcessingPlan plan;
  plan.jobs = plan_recording_jobs(r.wav_paths, r.out_path);  // outputs first: no work that cannot be written
  for (auto& job : plan.jobs) job.threads = r.threads_per_recording;
  plan.single = is_single(r.wav_paths);
  plan.config = io::load_system_config(r.config_path, r.key_policy);
  if (!r.nav_path.empty()) {
    // Survey navigation (geodetic, UTC, NMEA) is put on the first recording's clock.
    io::NavigationContext context = io::NavigationContext::from_config(plan.config);
    if (!context.start_utc && plan.single) {
      try {
        context.start_utc = io::recording_start_utc(plan.config, r.wav_paths.front());
      } catch (const dsp::WavError&) {
        // An unreadable recording is reported, with its usual message, when it is processed.
      }
    }
    plan.navigation = io::read_survey_navigation(r.nav_path, context).navigation;
  }
  if (plan.config.sound_velocity && !plan.config.sound_velocity->array_depth_m && r.nav_path.empty()) {
    throw std::runtime_error(r.config_path +
                             ": sound_velocity: without array_depth_m the array depth comes from the navigation; "
                             "give --nav or sound_velocity.array_depth_m");
  }
  check_paths(r, plan.config, plan.jobs);
  if (!plan.single) fs::create_directories(r.out_path);
  return plan;
}

}  // namespace usbl::frontend
