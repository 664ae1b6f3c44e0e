#include <usbl/dsp/wav_io.hpp>
#include <usbl/frontend/integrity.hpp>
#include <usbl/frontend/ping_processor.hpp>

#include <algorithm>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

namespace usbl::frontend {

struct SplitRecording::Worker {
  std::exception_ptr error;
  std::thread thread;
};

namespace {

constexpr std::size_t kSegmentBlockFrames = 65536;
// Each chunk costs a processor's set-up (the replicas and their moments, a few milliseconds)
// and its lead-in and trailing windows (a fraction of a second of audio), and the last chunk
// taken sets how long the other threads wait at the end. 128 hops (5 s at 192 kHz with
// 8192-point blocks) keeps the set-up to about a fifth of the smallest chunk's work at one
// ping per second; a short recording still gets about 4 chunks per thread, down to one hop
// each, so that its threads share it too.
constexpr std::int64_t kMinChunkHops = 128;
constexpr std::int64_t kChunksPerThread = 4;

// Guided sizes: each chunk is the remaining length over twice the thread count, so the
// chunks left when the threads meet at the end are small and none waits long for the others.
std::vector<std::pair<std::int64_t, std::int64_t>> chunk_ranges(std::int64_t frames, std::int64_t hop,
                                                                std::size_t threads) {
  const auto divisor = static_cast<std::int64_t>(2 * threads);
  const std::int64_t short_frames = frames / (kChunksPerThread * static_cast<std::int64_t>(threads)) / hop * hop;
  const std::int64_t min_frames = std::clamp(short_frames, hop, kMinChunkHops * hop);
  std::vector<std::int64_t> cuts;
  std::int64_t at = 0;
  // The last chunk is what is left under the minimum, so the smallest chunk is taken last.
  while (frames - at > min_frames) {
    at += std::max(min_frames, (frames - at) / divisor / hop * hop);
    cuts.push_back(at);
  }
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  std::int64_t from = std::numeric_limits<std::int64_t>::min();
  for (const std::int64_t cut : cuts) {
    ranges.emplace_back(from, cut);
    from = cut;
  }
  ranges.emplace_back(from, std::numeric_limits<std::int64_t>::max());
  return ranges;
}

// One chunk on a worker: the reader from the segment's first frame, the same sample checks
// that change samples as the whole-recording loop (absurd values zeroed), until its windows
// are done. Integer PCM is read within full scale, which the absurd limit (1000 x full scale)
// never reaches, so its samples are pushed as read.
void run_segment(PingProcessor& segment, dsp::WavReader& reader, std::vector<float>& block,
                 const std::atomic<bool>& stop) {
  if (segment.segment_done()) return;
  reader.seek(segment.first_frame());
  const auto channels = static_cast<std::size_t>(reader.channel_count());
  SampleIntegrityMonitor sanitiser(reader.channel_count(), reader.sample_rate_hz());
  const bool integer_pcm = reader.is_integer_pcm();
  std::int64_t done = segment.first_frame();
  while (!segment.segment_done() && !stop.load(std::memory_order_relaxed)) {
    const std::int64_t got = reader.read(block);
    if (got == 0) break;
    const std::span<float> samples(block.data(), static_cast<std::size_t>(got) * channels);
    if (!integer_pcm) sanitiser.observe(samples, done);
    segment.push(samples);
    done += got;
  }
  if (!stop.load(std::memory_order_relaxed)) segment.finish_segment();
}

}  // namespace

SplitRecording::SplitRecording(const std::filesystem::path& path, PingProcessor& whole, std::size_t threads)
    : SplitRecording(dsp::WavReader(path), whole, threads) {}

SplitRecording::SplitRecording(const dsp::WavReader& reader, PingProcessor& whole, std::size_t threads)
    : path_(reader.path()), whole_(whole) {
  if (threads < 1) throw std::invalid_argument("threads must be at least 1, got " + std::to_string(threads));
  channels_ = reader.channel_count();
  frames_ = reader.frame_count();
  lead_in_frames_ = whole.segment_lead_in_frames();
  ranges_ = chunk_ranges(frames_, whole.hop_samples(), threads);
  // Every chunk copies the whole processor's set-up and its own run of windows, which a
  // health-only processor keeps and never touches again.
  whole.monitor_health_only();
  for (std::size_t t = 1; t < threads; ++t) {
    workers_.push_back(std::make_unique<Worker>());
    Worker* w = workers_.back().get();
    w->thread = std::thread([this, w] {
      try {
        run_worker();
      } catch (...) {
        w->error = std::current_exception();
        stop_ = true;
      }
    });
  }
}

SplitRecording::~SplitRecording() {
  stop_and_wait();
}

std::unique_ptr<PingProcessor> SplitRecording::make_chunk(std::size_t k) const {
  return std::make_unique<PingProcessor>(whole_, ranges_[k].first, ranges_[k].second);
}

void SplitRecording::run_worker() {
  std::optional<dsp::WavReader> reader;
  std::vector<float> block;
  while (!stop_.load(std::memory_order_relaxed)) {
    const std::size_t k = next_chunk_.fetch_add(1);
    if (k >= ranges_.size()) return;
    auto chunk = make_chunk(k);
    if (!chunk->segment_done()) {
      if (!reader) {
        reader.emplace(path_);
        block.resize(kSegmentBlockFrames * static_cast<std::size_t>(channels_));
      }
      run_segment(*chunk, *reader, block, stop_);
    }
    // Handed to the reading thread, which alone touches the whole-recording processor.
    const std::lock_guard lock(finished_mutex_);
    finished_.push_back(std::move(chunk));
  }
}

void SplitRecording::adopt_finished() {
  std::vector<std::unique_ptr<PingProcessor>> done;
  {
    const std::lock_guard lock(finished_mutex_);
    done.swap(finished_);
  }
  for (auto& chunk : done) whole_.adopt_segment(*chunk);
}

void SplitRecording::stop_and_wait() {
  stop_ = true;
  for (auto& w : workers_) {
    if (w->thread.joinable()) w->thread.join();
  }
}

void SplitRecording::push_reading(std::span<const float> interleaved, std::int64_t first_frame, int channels) {
  const auto c = static_cast<std::size_t>(channels);
  const auto frames = static_cast<std::int64_t>(interleaved.size() / c);
  adopt_finished();
  // Take every chunk not yet taken that may start inside this block: its segment starts at
  // most lead_in_frames_ before its first lag, so it starts at or after first_frame.
  std::size_t k = next_chunk_.load();
  while (k < ranges_.size() && ranges_[k].first < first_frame + frames + lead_in_frames_) {
    if (next_chunk_.compare_exchange_weak(k, k + 1)) {
      reading_.push_back(make_chunk(k));
      ++reading_taken_;
      ++k;
    }
  }
  for (auto& chunk : reading_) {
    if (chunk->segment_done()) continue;
    const std::int64_t skip = chunk->first_frame() - first_frame;
    if (skip < 0) throw std::logic_error("SplitRecording::push_reading: a chunk starts before the frames pushed");
    const auto skip_samples = static_cast<std::size_t>(skip) * c;
    if (skip_samples < interleaved.size()) chunk->push(interleaved.subspan(skip_samples));
  }
  // A finished chunk's buffers are freed at once: only its fixes stay.
  std::erase_if(reading_, [&](auto& chunk) {
    if (!chunk->segment_done()) return false;
    chunk->finish_segment();
    whole_.adopt_segment(*chunk);
    return true;
  });
}

void SplitRecording::join() {
  for (auto& chunk : reading_) {
    chunk->finish_segment();
    whole_.adopt_segment(*chunk);
  }
  reading_.clear();
  // Chunks nobody has taken (a recording shorter than the reading thread's blocks reach) are
  // searched here, on silence past the end as finish_segment does.
  for (std::size_t k = next_chunk_.fetch_add(1); k < ranges_.size(); k = next_chunk_.fetch_add(1)) {
    auto chunk = make_chunk(k);
    ++reading_taken_;
    if (!chunk->segment_done()) {
      dsp::WavReader reader(path_);
      std::vector<float> block(kSegmentBlockFrames * static_cast<std::size_t>(channels_));
      run_segment(*chunk, reader, block, stop_);
    }
    whole_.adopt_segment(*chunk);
  }
  for (auto& w : workers_) {
    if (w->thread.joinable()) w->thread.join();
  }
  for (auto& w : workers_) {
    if (w->error) std::rethrow_exception(w->error);
  }
  adopt_finished();
}

}  // namespace usbl::frontend
