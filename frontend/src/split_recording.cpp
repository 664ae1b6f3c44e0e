#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/integrity.hpp>
#include <usbl/frontend/ping_processor.hpp>

#include <algorithm>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

namespace usbl::frontend {

struct SplitRecording::Segment {
  std::unique_ptr<PingProcessor> processor;
  std::exception_ptr error;
  std::thread thread;
};

namespace {

constexpr std::size_t kSegmentBlockFrames = 65536;
// Segment 0's share of the recording, times the thread count: the reading thread also
// checks every sample (about a fifth of a one-thread run).
constexpr double kFirstShare = 0.8;

// One segment: its own reader from the segment's first frame, the same sample checks that
// change samples as the whole-recording loop (absurd values zeroed), until its windows are done.
void run_segment(PingProcessor& segment, const std::filesystem::path& path, const std::atomic<bool>& stop) {
  if (segment.segment_done()) return;
  dsp::WavReader reader(path);
  reader.seek(segment.first_frame());
  const auto channels = static_cast<std::size_t>(reader.channel_count());
  SampleIntegrityMonitor sanitiser(reader.channel_count(), reader.sample_rate_hz());
  std::vector<float> block(kSegmentBlockFrames * channels);
  std::int64_t done = segment.first_frame();
  while (!segment.segment_done() && !stop.load(std::memory_order_relaxed)) {
    const std::int64_t got = reader.read(block);
    if (got == 0) break;
    const std::span<float> samples(block.data(), static_cast<std::size_t>(got) * channels);
    sanitiser.observe(samples, done);
    segment.push(samples);
    done += got;
  }
  if (!stop.load(std::memory_order_relaxed)) segment.finish_segment();
}

}  // namespace

SplitRecording::SplitRecording(const io::SystemConfig& config, const std::filesystem::path& path, PingProcessor& whole,
                               std::size_t threads, const FrontEndOptions& options)
    : whole_(whole) {
  if (threads < 1) throw std::invalid_argument("threads must be at least 1, got " + std::to_string(threads));
  const dsp::WavReader probe(path);
  const std::int64_t frames = probe.frame_count();
  const std::int64_t hop = whole.hop_samples();
  // Lag ranges on the block grid; each segment owns the windows starting in its range and
  // reads on past its end until they are done. Segment 0 runs on the caller's reading
  // thread, which also does the sample checks of the whole file, so it gets a smaller share.
  const double first_share = kFirstShare / static_cast<double>(threads);
  for (std::size_t t = 0; t < threads; ++t) {
    auto boundary = [&](std::size_t k) {
      if (k == 0) return std::numeric_limits<std::int64_t>::min();
      if (k == threads) return std::numeric_limits<std::int64_t>::max();
      const double fraction =
          first_share + (1.0 - first_share) * static_cast<double>(k - 1) / static_cast<double>(threads - 1);
      return static_cast<std::int64_t>(static_cast<double>(frames) * fraction) / hop * hop;
    };
    auto segment = std::make_unique<Segment>();
    segment->processor =
        std::make_unique<PingProcessor>(config, probe.sample_rate_hz(), probe.channel_count(), frames, options);
    segment->processor->restrict_to_segment(boundary(t), boundary(t + 1));
    segments_.push_back(std::move(segment));
  }
  whole.monitor_health_only();
  for (std::size_t t = 1; t < segments_.size(); ++t) {
    Segment* s = segments_[t].get();
    s->thread = std::thread([this, s, path] {
      try {
        run_segment(*s->processor, path, stop_);
      } catch (...) {
        s->error = std::current_exception();
      }
    });
  }
}

SplitRecording::~SplitRecording() {
  stop_and_wait();
}

void SplitRecording::stop_and_wait() {
  stop_ = true;
  for (auto& segment : segments_) {
    if (segment->thread.joinable()) segment->thread.join();
  }
}

void SplitRecording::push_reading(std::span<const float> interleaved, std::int64_t first_frame, int channels) {
  PingProcessor& segment = *segments_.front()->processor;
  if (segment.segment_done()) return;
  // The segment starts a few blocks before its first window, not necessarily at frame 0.
  const auto c = static_cast<std::size_t>(channels);
  const std::int64_t skip = segment.first_frame() - first_frame;
  if (skip < 0) throw std::logic_error("SplitRecording::push_reading: frames out of order");
  const auto skip_samples = static_cast<std::size_t>(skip) * c;
  if (skip_samples < interleaved.size()) segment.push(interleaved.subspan(skip_samples));
}

void SplitRecording::join() {
  segments_.front()->processor->finish_segment();
  for (auto& segment : segments_) {
    if (segment->thread.joinable()) segment->thread.join();
  }
  for (auto& segment : segments_) {
    if (segment->error) std::rethrow_exception(segment->error);
  }
  for (auto& segment : segments_) whole_.adopt_segment(*segment->processor);
}

}  // namespace usbl::frontend
