#pragma once
/// \file
/// \brief The signal front end: a multichannel recording becomes one Fix per ping and
/// transponder (method in docs/front-end.md).
///
/// Per ping p and transponder k the search window covers reply start times (at the
/// acoustic centre) from `t_tx + turnaround` (range 0) to where the next ping's reply could
/// begin (`t_tx(p+1) + turnaround`; for the last ping of an explicit list, one previous
/// interval later, or the end of the recording), narrowed by `processing.max_range_m`
/// (`t_tx + turnaround + 2 R_max / c`). Lags whose full reply would not fit in the
/// recording are excluded; a window with no such lag is `outside_recording`.
///
/// Memory: the recording is streamed in blocks of `fft_size` frames. The state is
/// O(fft_size x (channels + 2 x transponders)) samples for the filter bank (its outputs are
/// decimated baseband, hop / D per channel and transponder), plus per open
/// window (at most two per transponder) a (2K+1) x channels capture around the best peak
/// (around up to 10 regional peaks with `processing.first_arrival_db`)
/// (K = element spread in samples) and at most 2 x 16384 noise-power samples per channel; it does
/// not grow with the length of the recording or of the ping interval. memory_bound_bytes()
/// states it for a configuration. The fixes themselves (one small struct per ping and
/// transponder) are the only thing that grows.

#include <usbl/array/cycle_resolution.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/dsp/channel_health.hpp>
#include <usbl/dsp/matched_filter.hpp>
#include <usbl/dsp/wav_io.hpp>
#include <usbl/io/config.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <atomic>
#include <complex>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace usbl::frontend {

class TrackFilter;
struct CycleAidSettings;  // what the aid pass derives from the configuration (cycle_aid.cpp)

/// \brief Tuning of the front end beyond the configuration file.
struct FrontEndOptions {
  /// FFT size of the matched filter (power of two); 0 picks the smallest power of two
  /// >= max(8192, 4 x the longest replica).
  std::size_t fft_size = 0;
  /// Envelope-timing std used by the cycle search = this factor x the Cramer-Rao value
  /// 1/(2 pi B_rms sqrt(2 SNR)); covers the inefficiency of 3-point interpolation
  /// (measured ratio 0.97-1.04 at >= 30 dB, docs/front-end.md; 1.2 leaves room for the
  /// low-SNR threshold region).
  double coarse_sigma_factor = 1.2;
  array::CycleResolverSettings cycles;
  /// |sample| at or above this inside a reply marks the fix `clipped`.
  double clip_level = 0.9999;
  /// Sample-health thresholds (dropouts, stuck values, DC, dead channels; docs/robustness.md).
  dsp::ChannelHealthSettings health;
};

/// \brief Streams a recording through the matched filters and turns each ping's search
/// window into a Fix.
class PingProcessor {
 public:
  /// \brief Throws std::invalid_argument when the channel count differs from the number of
  /// array elements, a reply band reaches Nyquist, or the settings are invalid (the message
  /// names the value).
  PingProcessor(const io::SystemConfig& config, double sample_rate_hz, int channel_count, std::int64_t frame_count,
                FrontEndOptions options = {});
  /// \brief A segment of the same recording as `prototype` (a processor that has searched no
  /// window yet), as the prototype after restrict_to_segment(lag_from, lag_to) would be: the
  /// replicas, spectra, resolvers and schedule are copied, not built again, so cutting a
  /// recording into many segments costs one set-up. The prototype may monitor health only
  /// (monitor_health_only); throws std::logic_error when it has begun searching.
  PingProcessor(const PingProcessor& prototype, std::int64_t lag_from, std::int64_t lag_to);
  ~PingProcessor();
  PingProcessor(const PingProcessor&) = delete;
  PingProcessor& operator=(const PingProcessor&) = delete;

  /// \brief Feeds interleaved frames (any count, in order); frames beyond frame_count are ignored.
  void push(std::span<const float> interleaved);
  /// \brief Completes the stream (missing frames count as silence) and returns one fix per
  /// ping and transponder, ping-major. With navigation, fixes get p_local_m at t_rx (or status
  /// no_navigation when the navigation does not cover t_rx), and unless
  /// `processing.motion_correction` is false ok fixes are corrected for the array's motion
  /// (MotionCorrector: range-Doppler coupling, aperture compression, return leg, direction
  /// epoch; transponders static).
  /// Detections whose reply meets a sample fault on any channel become stuck_channel,
  /// dropout or dead_channel, replies running into the next ping reply_overlap, and a DC
  /// offset is noted in Fix::flags (docs/front-end.md, "Sample health").
  /// The cycle aid's pass decides the transponders on up to `threads` threads (the fixes do
  /// not depend on the count).
  [[nodiscard]] std::vector<positioning::Fix> finish(const positioning::Navigation* navigation = nullptr,
                                                     std::size_t threads = 1);

  [[nodiscard]] std::size_t fft_size() const;
  [[nodiscard]] std::size_t ping_count() const { return pings_.size(); }
  /// \brief Upper bound of the front end's working memory in bytes (see file comment).
  [[nodiscard]] std::size_t memory_bound_bytes() const;

  // One recording on several threads (process_recording_split): each segment processor
  // searches the windows starting in its own lag range and is fed from a frame a few blocks
  // before it, on the same block grid as the whole stream, so every block it filters and
  // every fix it makes are those of the whole run; one health-only processor sees every
  // sample for the sample-health checks and finishes the merged fixes.

  /// \brief Lags the filter bank advances per block; segments start on multiples of it.
  [[nodiscard]] std::int64_t hop_samples() const;
  /// \brief At most this many frames before the first lag of its range does a segment start
  /// (restrict_to_segment): the element spread and two hops of tails, on the hop grid.
  [[nodiscard]] std::int64_t segment_lead_in_frames() const;
  /// \brief Makes this processor the segment that searches the windows whose first lag lies
  /// in [lag_from, lag_to); frames are then pushed from first_frame(), and the sample-health
  /// monitor is off. Call before the first push. Throws std::logic_error after one.
  void restrict_to_segment(std::int64_t lag_from, std::int64_t lag_to);
  /// \brief This processor only monitors sample health: push() feeds the monitor, finish()
  /// completes the fixes taken with adopt_segment(). Call before the first push. It keeps its
  /// windows unsearched, so segments may be copied from it (on any thread) while it is pushed.
  void monitor_health_only();
  /// \brief The frame the next push() starts at (0 unless restricted to a segment).
  [[nodiscard]] std::int64_t first_frame() const { return frames_seen_; }
  /// \brief True once every window of a segment has its fix.
  [[nodiscard]] bool segment_done() const;
  /// \brief Completes a segment as finish() completes a stream (missing frames are silence),
  /// without the steps that need the whole recording.
  void finish_segment();
  /// \brief Takes a finished segment's fixes (and where their replies lie, for the health checks).
  void adopt_segment(PingProcessor& segment);

 private:
  struct Candidate;
  struct Window;
  struct TransponderState;
  struct BlockView;
  void run_block();
  void update_window(Window& w, std::size_t transponder, std::int64_t block_start);
  struct ElementTiming;
  // The direction of one fix from the plane-wave solve: per element the arrivals it used and
  // the wavefront curvature's phase taken out of them (zero without the near-field pass).
  struct PlaneWaveDirection {
    array::DirectionSolution solution;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    std::vector<double> arrival_s;
    std::vector<double> curvature_phase_rad;
  };
  positioning::Fix finalise(Window& w);
  [[nodiscard]] const Candidate& choose_candidate(const Window& w) const;
  [[nodiscard]] std::optional<ElementTiming> time_elements(const Window& w, const Candidate& chosen) const;
  void note_reply_span(const Window& w, const std::vector<double>& arrival_s);
  [[nodiscard]] double centre_arrival_s(const std::vector<double>& arrival_s, const Eigen::Vector3d& u) const;
  void set_range(positioning::Fix& f, std::size_t transponder, double t_rx_s) const;
  void refine_near_field(const array::CycleResolver& resolver, const array::DirectionPrior* prior,
                         std::size_t transponder, const array::ElementObservations& obs, PlaneWaveDirection& d,
                         positioning::Fix& f) const;
  // How the matched filter compressed the chosen reply: into one peak; into a flat peak that
  // still falls away within the capture (a second arrival inside the main lobe, as a surface
  // image); or not at all (a waveform that is not the replica).
  enum class PeakShape : unsigned char { compressed, broadened, uncompressed };  // one byte: kept per fix
  [[nodiscard]] PeakShape peak_shape(std::size_t transponder, const Candidate& chosen, double snr_db) const;
  [[nodiscard]] positioning::FixStatus integrity_status(std::size_t transponder, PeakShape shape, bool position_prior,
                                                        const array::ElementObservations& obs,
                                                        const PlaneWaveDirection& d) const;
  // The fix from a resolved solve: near-field pass, phases, cosines, position and the
  // integrity checks. position_prior: `prior` comes from a known position (survey or tracked
  // reference) with navigation, not from the ping's own or its neighbours' envelopes.
  void complete_fix(positioning::Fix& f, const array::CycleResolver& resolver, const array::DirectionPrior* prior,
                    std::size_t transponder, const array::ElementObservations& obs, PlaneWaveDirection& d,
                    PeakShape shape, bool position_prior) const;
  // What a fix's cycles can be decided again from, with a prior (cycle_aid.cpp).
  // Of the ping's own solve only what the aid reads is kept: this is held for every fix until
  // finish().
  struct FixEvidence {
    FixEvidence(array::ElementObservations observations, const array::DirectionSolution& single, PeakShape peak_shape);
    array::ElementObservations obs;
    Eigen::Vector2d coarse_cosines_xy;
    Eigen::Matrix2d coarse_covariance_xy;
    Eigen::Vector3d coarse_u_array;
    Eigen::Matrix3d fine_covariance;
    double wrong_cycle_probability = 1.0;
    bool single_ping_resolved = false;
    PeakShape shape = PeakShape::compressed;
  };
  void aid_cycles(const positioning::Navigation* navigation, std::size_t threads);
  // What one fix of the aid pass is decided from (cycle_aid.cpp), and its pose and known
  // position's prior (found again where needed rather than kept per fix).
  struct FixAid;
  struct FixContext;
  [[nodiscard]] FixContext fix_context(const positioning::Fix& f, const positioning::Navigation* navigation,
                                       const CycleAidSettings& s) const;
  // Per fix of one transponder (indices into fixes_, in order) its evidence, pose and known
  // position's prior; returns the fixes (in order) that the chains decide.
  [[nodiscard]] std::vector<std::size_t> collect_aids(const std::vector<std::size_t>& fixes,
                                                      const positioning::Navigation* navigation,
                                                      const CycleAidSettings& s, std::vector<FixAid>& aids) const;
  // One transponder's alias chains over its listed fixes, cut where the envelope jumps.
  void decide_chains(std::size_t transponder, const std::vector<std::size_t>& chain_fixes, const CycleAidSettings& s,
                     std::vector<FixAid>& aids) const;
  // One fix decided again and fed to its transponder's track (the filtered output).
  void aid_fix(positioning::Fix& f, const FixAid& a, TrackFilter& track, const CycleAidSettings& s,
               const positioning::Navigation* navigation) const;
  // One fix's cycles decided again with its prior (or none), the innovation test on the prior
  // (gate_direction: chi-square, 2 dof) and the fix completed or left ambiguous; returns the
  // solve the decision rests on.
  array::DirectionSolution decide_cycles(positioning::Fix& f, std::size_t transponder, const FixEvidence& ev,
                                         const array::DirectionPrior* prior, bool position_prior,
                                         double gate_direction) const;
  void apply_health(std::vector<positioning::Fix>& fixes);
  // Detections that another transponder's reply explains through this one's filter become
  // no_detection (docs/front-end.md, "Detection, noise floor, SNR").
  void reject_crosstalk(std::vector<positioning::Fix>& fixes) const;
  void activate_windows(std::int64_t upto_lag);
  void allocate_stream();
  void start_segment();
  void drain(bool whole_stream);
  enum class StreamRole { whole, segment, health_only };
  StreamRole role_ = StreamRole::whole;
  void schedule_windows(double duration_s);

  io::SystemConfig config_;
  array::ArrayGeometry geometry_;
  double sample_rate_hz_;
  int channels_;
  std::int64_t frame_count_;
  FrontEndOptions options_;
  std::unique_ptr<dsp::MatchedFilterBank> bank_;
  std::vector<array::CycleResolver> resolvers_;
  // The same with the probability decision of the aided modes (processing.cycle_aid).
  std::vector<array::CycleResolver> aided_resolvers_;
  std::vector<std::pair<std::int64_t, FixEvidence>> evidence_;  // key ping x transponders + k
  std::vector<double> rms_bandwidth_hz_;
  std::vector<std::int64_t> first_arrival_region_samples_;  // per transponder; 0 = strongest peak only
  std::vector<std::size_t> replica_length_;
  std::vector<double> pings_;        // t_tx per ping
  std::int64_t spread_samples_ = 0;  // K
  // Baseband matched filter (docs/throughput.md): per transponder the decimation D and the
  // grid samples kept from the previous block (enough for a capture at its first lag).
  std::vector<std::int64_t> decimation_;
  std::vector<std::int64_t> tail_grid_;
  // Sample buffers: resize() leaves the floats uninitialised (push() overwrites them) and
  // 64-byte alignment lets the filter bank transform them without a copy.
  template <class T>
  struct SampleAllocator {
    using value_type = T;
    SampleAllocator() = default;
    template <class U>
    explicit SampleAllocator(const SampleAllocator<U>& /*other*/) {}
    T* allocate(std::size_t n) { return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64})); }
    void deallocate(T* p, std::size_t /*n*/) { ::operator delete (p, std::align_val_t{64}); }
    template <class U>
    void construct(U* p) noexcept {
      ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    bool operator==(const SampleAllocator& /*other*/) const { return true; }
  };
  // Streaming state.
  std::vector<std::vector<float, SampleAllocator<float>>> pending_;  // per channel, samples from block_start_
  std::int64_t block_start_ = 0;
  std::int64_t frames_seen_ = 0;
  std::vector<std::vector<std::vector<std::complex<float>>>> outputs_;  // [transponder][channel][grid lag]
  std::vector<std::vector<std::vector<std::complex<float>>>> tails_;    // last tail_grid_ of previous block
  std::vector<std::unique_ptr<Window>> waiting_;                        // sorted by start lag
  std::size_t next_waiting_ = 0;
  std::vector<std::unique_ptr<Window>> active_;
  std::vector<positioning::Fix> fixes_;
  // Sample health: the monitor sees every pushed frame; finalise() notes where each
  // fix's reply lies on every channel, and finish() marks the fixes whose reply meets a fault.
  dsp::ChannelHealthMonitor health_;
  struct ReplySpan {
    std::vector<std::pair<std::int64_t, std::int64_t>> samples;  // per channel, [first, last]
  };
  std::vector<std::pair<std::int64_t, ReplySpan>> reply_spans_;  // key ping x transponders + k
};

/// \brief The defaults, overridden by the configuration's optional `processing:` keys
/// (fft_size, coarse_sigma_factor, cycle_decision_margin).
[[nodiscard]] FrontEndOptions front_end_options(const io::ProcessingConfig& processing);

/// \brief The checks a recording must pass against the configuration before processing: one
/// channel per element, every reply band below Nyquist, at least one ping inside the recording.
/// Throws core::InputError naming `name` (or the configuration's key).
void check_recording_fits(const io::SystemConfig& config, const std::string& name, int channels, double sample_rate_hz,
                          std::int64_t frames);

/// \brief Reads a whole recording block by block through a PingProcessor configured with
/// front_end_options(config.processing). Throws dsp::WavError, or InputError naming the file
/// when its channel count or sample rate does not suit the configuration, when a sample is
/// NaN or infinite (naming the frame and channel), or when no ping of the configuration's
/// schedule lies inside the recording (naming the configuration and the key). `progress`
/// (optional) receives the fraction done. The integrity checks (integrity.hpp) give their
/// statuses to the fixes and their per-recording warnings to `warnings` (when given).
/// With `threads` > 1 the recording is split into that many overlapping time ranges, each
/// read and filtered on its own thread (process_recording_split); the fixes are identical to
/// one thread's.
[[nodiscard]] std::vector<positioning::Fix> process_recording(const io::SystemConfig& config, dsp::WavReader& reader,
                                                              const positioning::Navigation* navigation,
                                                              const std::function<void(double)>& progress = {},
                                                              std::vector<std::string>* warnings = nullptr,
                                                              std::size_t threads = 1);
/// \brief One recording on `threads` threads: `whole` (constructed for the recording, before
/// any push) becomes the health-only processor fed by the caller's reading loop, and the
/// recording's windows are cut into chunks of consecutive lag ranges, each searched by its
/// own segment processor. The chunks shrink towards the end of the recording and are taken
/// in order by whichever thread is free: the caller's loop takes the next chunk when its read
/// position reaches it (push_reading), each of the `threads` - 1 worker threads takes the
/// next one with its own reader of `path`. So the share of each thread follows from the
/// cost it actually meets (the reading thread also checks every sample) rather than from a
/// fixed split. join() hands the fixes to `whole`. The destructor stops and joins threads
/// still running (after an error in the caller's loop).
class SplitRecording {
 public:
  SplitRecording(const std::filesystem::path& path, PingProcessor& whole, std::size_t threads);
  /// \brief The same, for the recording `reader` has open (its path, channels and length are
  /// taken from it, so the file is not opened again before the workers start).
  SplitRecording(const dsp::WavReader& reader, PingProcessor& whole, std::size_t threads);
  ~SplitRecording();
  SplitRecording(const SplitRecording&) = delete;
  SplitRecording& operator=(const SplitRecording&) = delete;
  /// \brief The caller's checked frames from `first_frame` on, in order: fed to the chunks the
  /// reading thread takes.
  void push_reading(std::span<const float> interleaved, std::int64_t first_frame, int channels);
  /// \brief Waits for every chunk and gives its fixes to the whole-recording processor;
  /// rethrows the first exception of a worker thread.
  void join();
  /// \brief How many chunks the recording is cut into (chunk_lag_range(k) for each).
  [[nodiscard]] std::size_t chunk_count() const { return ranges_.size(); }
  /// \brief The lags [first, last) whose windows chunk k searches.
  [[nodiscard]] std::pair<std::int64_t, std::int64_t> chunk_lag_range(std::size_t k) const { return ranges_.at(k); }
  /// \brief How many chunks the reading thread searched (the rest were the workers').
  [[nodiscard]] std::size_t chunks_on_reading_thread() const { return reading_taken_; }

 private:
  struct Worker;
  std::filesystem::path path_;
  PingProcessor& whole_;
  int channels_ = 0;
  std::int64_t frames_ = 0;
  std::int64_t lead_in_frames_ = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges_;
  std::atomic<std::size_t> next_chunk_{0};
  std::size_t reading_taken_ = 0;
  std::vector<std::unique_ptr<PingProcessor>> reading_;
  std::mutex finished_mutex_;
  std::vector<std::unique_ptr<PingProcessor>> finished_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::atomic<bool> stop_{false};
  [[nodiscard]] std::unique_ptr<PingProcessor> make_chunk(std::size_t k) const;
  void run_worker();
  void adopt_finished();
  void stop_and_wait();
};

}  // namespace usbl::frontend
