#pragma once
/// \file
/// \brief Everything `usbl process` settles before the first sample is read: which recording
/// goes to which fixes file, the configuration, the navigation on the recording clock, and
/// that no output overwrites an input.

#include <usbl/core/unknown_keys.hpp>
#include <usbl/frontend/recording_jobs.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/navigation.hpp>

#include <optional>
#include <string>
#include <vector>

namespace usbl::frontend {

/// \brief The command line of a processing run.
struct ProcessingRequest {
  std::string config_path;
  std::vector<std::string> wav_paths;  ///< files or folders of recordings
  std::string nav_path;                ///< empty: fixes in the array and vessel frames only
  std::string out_path;                ///< the fixes file of one recording, else a folder
  std::size_t threads_per_recording = 1;  ///< time ranges of one recording processed at once
  core::UnknownKeyPolicy key_policy = core::UnknownKeyPolicy::error;
};

/// \brief What the run will do.
struct ProcessingPlan {
  std::vector<RecordingJob> jobs;
  bool single = false;  ///< one recording file: `out_path` is its fixes file
  io::SystemConfig config;
  std::optional<positioning::Navigation> navigation;
  [[nodiscard]] const positioning::Navigation* navigation_or_null() const {
    return navigation ? &*navigation : nullptr;
  }
};

/// \brief With one recording file `out_path` is the fixes file; otherwise it is a folder and
/// recording `<dir>/<stem>.<ext>` gives `<out>/<stem>.fixes.csv`. Throws core::UsageError for
/// a command line that cannot be right (a navigation file among the recordings, a file name
/// for several outputs), std::runtime_error when two recordings would write one file.
[[nodiscard]] std::vector<RecordingJob> plan_recording_jobs(const std::vector<std::string>& wav_paths,
                                                            const std::string& out_path);

/// \brief Outputs checked first, then the configuration and navigation read (survey navigation
/// put on the first recording's clock) and the output folder created. Throws core::UsageError,
/// core::InputError or std::runtime_error naming the file.
[[nodiscard]] ProcessingPlan plan_processing(const ProcessingRequest& request);

}  // namespace usbl::frontend
