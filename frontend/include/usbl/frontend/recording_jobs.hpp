#pragma once
/// \file
/// \brief Recordings processed into fixes files: one job, or many on several threads (`usbl
/// process`, the Python module).

#include <usbl/io/config.hpp>
#include <usbl/positioning/navigation.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace usbl::frontend {

/// \brief One recording and the fixes file it is written to.
struct RecordingJob {
  std::filesystem::path wav_path;
  std::filesystem::path out_path;
  /// Threads on this one recording (time ranges, process_recording); the fixes do not depend on it.
  std::size_t threads = 1;
};

/// \brief What a job did: the summary line ("wrote N fixes to ... (counts)") or, when it
/// failed, one line naming the file; the integrity warnings of the recording either way.
struct RecordingJobResult {
  bool ok = false;
  std::string message;
  std::vector<std::string> warnings;
};

/// \brief True for the file names `usbl process` takes from a folder: .wav, .w64, .rf64, .flac.
[[nodiscard]] bool is_recording_file_name(const std::filesystem::path& path);

/// \brief Files as given; each folder contributes its recordings (not recursively), sorted so
/// that the job order is reproducible. Throws std::runtime_error for a folder without one.
[[nodiscard]] std::vector<std::filesystem::path> expand_recording_inputs(const std::vector<std::string>& inputs);

/// \brief Reads, checks the front end's memory against `max_memory_bytes`, processes and writes
/// the fixes (with the survey columns when the configuration has a geodetic origin and the
/// recording a UTC start). Throws on failure; settings that only fail against this recording
/// name both the configuration and the recording.
[[nodiscard]] RecordingJobResult process_recording_job(const io::SystemConfig& config, const std::string& config_path,
                                                       const positioning::Navigation* navigation,
                                                       const RecordingJob& job,
                                                       const std::function<void(double)>& progress,
                                                       std::uint64_t max_memory_bytes);

/// \brief All jobs on `threads` threads from a shared queue (the configuration and navigation
/// shared read-only, every recording with its own reader and processor). `report` is called
/// once per job, never concurrently; a failed job does not stop the others. Returns the
/// number that failed.
std::size_t process_recording_jobs(const io::SystemConfig& config, const std::string& config_path,
                                   const positioning::Navigation* navigation, const std::vector<RecordingJob>& jobs,
                                   std::size_t threads, std::uint64_t max_memory_bytes,
                                   const std::function<void(const RecordingJobResult&)>& report);

}  // namespace usbl::frontend
