#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/fix_summary.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/frontend/recording_jobs.hpp>
#include <usbl/frontend/resources.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/recording_time.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace usbl::frontend {

bool is_recording_file_name(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".wav" || ext == ".w64" || ext == ".rf64" || ext == ".flac";
}

std::vector<std::filesystem::path> expand_recording_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::filesystem::path> recordings;
  for (const auto& input : inputs) {
    const std::filesystem::path path(input);
    if (!std::filesystem::is_directory(path)) {
      recordings.push_back(path);
      continue;
    }
    std::vector<std::filesystem::path> in_folder;
    for (const auto& entry : std::filesystem::directory_iterator(path)) {
      if (entry.is_regular_file() && is_recording_file_name(entry.path())) in_folder.push_back(entry.path());
    }
    if (in_folder.empty()) throw std::runtime_error(input + ": folder holds no .wav/.w64/.rf64/.flac recording");
    std::sort(in_folder.begin(), in_folder.end());
    recordings.insert(recordings.end(), in_folder.begin(), in_folder.end());
  }
  return recordings;
}

RecordingJobResult process_recording_job(const io::SystemConfig& config, const std::string& config_path,
                                         const positioning::Navigation* navigation, const RecordingJob& job,
                                         const std::function<void(double)>& progress,
                                         std::uint64_t max_memory_bytes) {
  dsp::WavReader reader(job.wav_path.string());
  check_front_end_memory(config, reader.sample_rate_hz(), reader.channel_count(), reader.frame_count(),
                         max_memory_bytes);
  RecordingJobResult result;
  std::vector<positioning::Fix> fixes;
  try {
    fixes = process_recording(config, reader, navigation, progress, &result.warnings, job.threads);
  } catch (const std::invalid_argument& e) {
    // Settings that only fail against this recording (rate, length): name both files.
    throw std::runtime_error(config_path + " with " + job.wav_path.string() + ": " + e.what());
  }
  const auto frame = config.local_frame();
  const auto start_utc = frame ? io::recording_start_utc(config, job.wav_path) : std::nullopt;
  if (frame && start_utc) {
    io::write_fixes_csv(job.out_path, fixes, *frame, *start_utc);
  } else {
    io::write_fixes_csv(job.out_path, fixes);
  }
  result.ok = true;
  result.message = "wrote " + std::to_string(fixes.size()) + " fixes to " + job.out_path.string() + " " +
                   fixes_summary_text(config, navigation, fixes);
  return result;
}

std::size_t process_recording_jobs(const io::SystemConfig& config, const std::string& config_path,
                                   const positioning::Navigation* navigation, const std::vector<RecordingJob>& jobs,
                                   std::size_t threads, std::uint64_t max_memory_bytes,
                                   const std::function<void(const RecordingJobResult&)>& report) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> failed{0};
  std::mutex report_mutex;
  auto worker = [&] {
    for (std::size_t i = next.fetch_add(1); i < jobs.size(); i = next.fetch_add(1)) {
      RecordingJobResult result;
      try {
        result = process_recording_job(config, config_path, navigation, jobs[i], {}, max_memory_bytes);
      } catch (const std::exception& e) {
        ++failed;
        // Errors from the reader already start with the file name; others get it here.
        const std::string what = e.what();
        const std::string wav = jobs[i].wav_path.string();
        result.message = what.find(wav) == std::string::npos ? wav + ": " + what : what;
      }
      const std::lock_guard lock(report_mutex);
      report(result);
    }
  };
  const std::size_t count = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(jobs.size(), 1));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return failed;
}

}  // namespace usbl::frontend
