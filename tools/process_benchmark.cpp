// Whole-run throughput of `usbl process` against the streaming bound, measured in the same run.
//
//   process_benchmark --config system.yaml --wav recording.wav [--repeat N] [--threads N]
//
// Prints one JSON object (docs/throughput.md): the front end (process_recording: read +
// sample checks + matched filter + detection + estimation, navigation off) on one thread;
// the bound, its two parts each timed on its own: the file streamed through libsndfile in
// 65536-frame blocks (`read_s`), and one fft_size-point single-precision r2c FFTW transform
// per channel per hop of the front end's bank on samples already in memory (`fft_s`); the
// ratios of the front end to the bound (read + FFT) and to the read alone; the older
// combined pass (read + copy + transform, `fft_only_s`); with --threads N the same front end
// on N threads, its speed-up and whether its fixes file equals the one-thread one; the
// real-time factor and the peak resident memory. Each time is the best of --repeat runs
// (the passes alternate within each repeat).
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/replica.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/ping_processor.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/positioning/fixes.hpp>

#include <fftw3.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports kB
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU time of this thread: on a shared machine the wall time includes the time other
// processes held the core; the CPU time is the work itself (both are reported).
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double wall_s = 1e300;
  double cpu_s = 1e300;
  void keep_best(double wall, double cpu) {
    wall_s = std::min(wall_s, wall);
    cpu_s = std::min(cpu_s, cpu);
  }
};

// Part of the bound: streaming the file through libsndfile in 65536-frame blocks (the block
// size of process_recording), reading and converting the samples only.
Timing read_only_pass(const std::string& wav_path) {
  usbl::dsp::WavReader reader(wav_path);
  std::vector<float> interleaved(static_cast<std::size_t>(reader.channel_count()) * 65536);
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_s();
  double checksum = 0.0;
  while (reader.read(interleaved) > 0) checksum += interleaved[0];
  Timing t;
  t.keep_best(seconds_since(start), thread_cpu_s() - cpu0);
  volatile double sink = checksum;
  (void)sink;
  return t;
}

// The other part: one r2c forward transform per channel and hop over the recording's
// length, on aligned buffers already holding samples (the first fft_size frames of the file).
Timing forward_fft_pass(const std::string& wav_path, std::size_t fft_size, std::size_t hop_samples) {
  usbl::dsp::WavReader reader(wav_path);
  const auto channels = static_cast<std::size_t>(reader.channel_count());
  const auto blocks = static_cast<std::size_t>((reader.frame_count() + static_cast<std::int64_t>(hop_samples) - 1) /
                                               static_cast<std::int64_t>(hop_samples));
  std::vector<float> interleaved(channels * fft_size, 0.0f);
  (void)reader.read(interleaved);
  std::vector<float*> in(channels);
  for (std::size_t c = 0; c < channels; ++c) {
    in[c] = fftwf_alloc_real(fft_size);
    for (std::size_t k = 0; k < fft_size; ++k) in[c][k] = interleaved[k * channels + c];
  }
  fftwf_complex* out = fftwf_alloc_complex(fft_size / 2 + 1);
  fftwf_plan plan = fftwf_plan_dft_r2c_1d(static_cast<int>(fft_size), in[0], out, FFTW_ESTIMATE);
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_s();
  double checksum = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::size_t c = 0; c < channels; ++c) {
      fftwf_execute_dft_r2c(plan, in[c], out);
      checksum += out[1][0];
    }
  }
  Timing t;
  t.keep_best(seconds_since(start), thread_cpu_s() - cpu0);
  fftwf_destroy_plan(plan);
  for (float* p : in) fftwf_free(p);
  fftwf_free(out);
  volatile double sink = checksum;
  (void)sink;
  return t;
}

double process_cpu_s() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

std::string fixes_file_text(const std::vector<usbl::positioning::Fix>& fixes, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / name;
  usbl::io::write_fixes_csv(path, fixes);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::remove(path);
  return text.str();
}

// The unavoidable work: read every sample and forward-transform it once per hop.
Timing fft_only_pass(const std::string& wav_path, std::size_t fft_size, std::size_t hop_samples) {
  usbl::dsp::WavReader reader(wav_path);
  const auto channels = static_cast<std::size_t>(reader.channel_count());
  std::vector<float> interleaved(channels * hop_samples);
  float* in = fftwf_alloc_real(fft_size);
  fftwf_complex* out = fftwf_alloc_complex(fft_size / 2 + 1);
  fftwf_plan plan = fftwf_plan_dft_r2c_1d(static_cast<int>(fft_size), in, out, FFTW_ESTIMATE);
  std::vector<std::vector<float>> history(channels, std::vector<float>(fft_size, 0.0f));
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = thread_cpu_s();
  double checksum = 0.0;
  while (true) {
    const auto frames = static_cast<std::size_t>(reader.read(interleaved));
    if (frames == 0) break;
    for (std::size_t c = 0; c < channels; ++c) {
      auto& h = history[c];
      std::move(h.begin() + static_cast<std::ptrdiff_t>(frames), h.end(), h.begin());
      for (std::size_t k = 0; k < frames; ++k) h[fft_size - frames + k] = interleaved[k * channels + c];
      std::copy(h.begin(), h.end(), in);
      fftwf_execute(plan);
      checksum += out[1][0];
    }
  }
  Timing t;
  t.keep_best(seconds_since(start), thread_cpu_s() - cpu0);
  fftwf_destroy_plan(plan);
  fftwf_free(in);
  fftwf_free(out);
  volatile double sink = checksum;  // keeps the transforms from being optimised away
  (void)sink;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path, wav_path;
  int repeat = 1;
  std::size_t threads = 1;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string key = argv[k];
    if (key == "--config")
      config_path = argv[k + 1];
    else if (key == "--wav")
      wav_path = argv[k + 1];
    else if (key == "--repeat")
      repeat = std::max(1, std::stoi(argv[k + 1]));
    else if (key == "--threads")
      threads = static_cast<std::size_t>(std::max(1, std::stoi(argv[k + 1])));
  }
  if (config_path.empty() || wav_path.empty()) {
    std::cerr << "usage: process_benchmark --config system.yaml --wav recording.wav [--repeat N] [--threads N]\n";
    return 2;
  }
  try {
    const auto config = usbl::io::load_system_config(config_path);
    Timing process, threaded, fft_only, read_only, fft;
    double threaded_cpu_s = 1e300;
    bool identical = true;
    std::size_t fixes = 0, ok = 0, fft_size = 0, hop = 0;
    double duration_s = 0.0, sample_rate_hz = 0.0;
    int channels = 0;
    for (int r = 0; r < repeat; ++r) {
      usbl::dsp::WavReader reader(wav_path);
      duration_s = static_cast<double>(reader.frame_count()) / reader.sample_rate_hz();
      sample_rate_hz = reader.sample_rate_hz();
      channels = reader.channel_count();
      const auto start = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_s();
      const auto result = usbl::frontend::process_recording(config, reader, nullptr);
      process.keep_best(seconds_since(start), thread_cpu_s() - cpu0);
      fixes = result.size();
      ok = static_cast<std::size_t>(std::count_if(
          result.begin(), result.end(), [](const auto& f) { return f.status == usbl::positioning::FixStatus::ok; }));
      if (threads > 1) {
        usbl::dsp::WavReader again(wav_path);
        const auto t0 = std::chrono::steady_clock::now();
        const double all0 = process_cpu_s();
        const auto split = usbl::frontend::process_recording(config, again, nullptr, {}, nullptr, threads);
        threaded.keep_best(seconds_since(t0), 0.0);
        threaded_cpu_s = std::min(threaded_cpu_s, process_cpu_s() - all0);
        identical = identical && fixes_file_text(split, "process_benchmark_split.csv") ==
                                     fixes_file_text(result, "process_benchmark_one.csv");
      }
      // Same FFT size and hop as the front end used.
      const usbl::frontend::PingProcessor probe(config, reader.sample_rate_hz(), reader.channel_count(),
                                                reader.frame_count(),
                                                usbl::frontend::front_end_options(config.processing));
      fft_size = probe.fft_size();
      hop = static_cast<std::size_t>(probe.hop_samples());
      const Timing f = fft_only_pass(wav_path, fft_size, hop);
      fft_only.keep_best(f.wall_s, f.cpu_s);
      const Timing rd = read_only_pass(wav_path);
      read_only.keep_best(rd.wall_s, rd.cpu_s);
      const Timing tr = forward_fft_pass(wav_path, fft_size, hop);
      fft.keep_best(tr.wall_s, tr.cpu_s);
    }
    const double samples = duration_s * sample_rate_hz * channels;
    const double bound_s = read_only.wall_s + fft.wall_s, bound_cpu_s = read_only.cpu_s + fft.cpu_s;
    std::printf(
        "{\"recording_s\": %.3f, \"sample_rate_hz\": %.0f, \"channels\": %d, \"transponders\": %zu, "
        "\"fixes\": %zu, \"fixes_ok\": %zu, \"fft_size\": %zu, \"hop_samples\": %zu, \"repeat\": %d, "
        "\"process_s\": %.4f, \"read_s\": %.4f, \"fft_s\": %.4f, \"bound_s\": %.4f, "
        "\"ratio_to_bound\": %.3f, \"ratio_to_read\": %.3f, "
        "\"process_cpu_s\": %.4f, \"read_cpu_s\": %.4f, \"fft_cpu_s\": %.4f, \"bound_cpu_s\": %.4f, "
        "\"ratio_to_bound_cpu\": %.3f, \"ratio_to_read_cpu\": %.3f, "
        "\"fft_only_s\": %.4f, \"fft_only_cpu_s\": %.4f, \"ratio_to_fft_only_cpu\": %.3f, "
        "\"realtime_factor\": %.1f, \"realtime_factor_cpu\": %.1f, \"samples_per_s\": %.4g, ",
        duration_s, sample_rate_hz, channels, config.transponders.size(), fixes, ok, fft_size, hop, repeat,
        process.wall_s, read_only.wall_s, fft.wall_s, bound_s, process.wall_s / bound_s,
        process.wall_s / read_only.wall_s, process.cpu_s, read_only.cpu_s, fft.cpu_s, bound_cpu_s,
        process.cpu_s / bound_cpu_s, process.cpu_s / read_only.cpu_s, fft_only.wall_s, fft_only.cpu_s,
        process.cpu_s / fft_only.cpu_s, duration_s / process.wall_s, duration_s / process.cpu_s,
        samples / process.wall_s);
    if (threads > 1) {
      std::printf(
          "\"threads\": %zu, \"threads_process_s\": %.4f, \"threads_cpu_s\": %.4f, "
          "\"threads_speedup\": %.3f, \"threads_fixes_identical\": %s, ",
          threads, threaded.wall_s, threaded_cpu_s, process.wall_s / threaded.wall_s, identical ? "true" : "false");
    }
    std::printf("\"peak_rss_mb\": %.1f}\n", peak_rss_mb());
  } catch (const std::exception& e) {
    std::cerr << "process_benchmark: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
