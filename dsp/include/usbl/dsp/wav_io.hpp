#pragma once
/// \file
/// \brief Reading and writing multichannel recordings through libsndfile.
///
/// Samples are floats in [-1, 1) on the recording's own scale (PCM is normalised by
/// libsndfile, float/double files are passed through). Reading is block-wise so memory
/// does not grow with the file length.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

struct sf_private_tag;  // libsndfile's SNDFILE, kept out of the header

namespace usbl::dsp {

/// \brief A recording could not be opened, read or written; the message names the file
/// and the reason.
class WavError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// \brief Sample encoding of a written file.
enum class SampleFormat { pcm16, pcm24, pcm32, float32, float64 };
/// \brief File container of a written file (rf64 for files above 4 GB).
enum class Container { wav, w64, rf64, flac };

/// \brief The Broadcast WAV (EBU Tech 3285) `bext` fields that date a recording: the
/// origination date and time as written, and the first sample's count since midnight.
struct BroadcastTime {
  std::string origination_date;  ///< `yyyy-mm-dd` (any one-character separator)
  std::string origination_time;  ///< `hh:mm:ss`
  std::uint64_t time_reference_samples = 0;
};

/// \brief Block reader over any file libsndfile opens (WAV, W64, RF64, FLAC, ...).
class WavReader {
 public:
  /// \brief Opens the file; throws WavError when it is unreadable, has no channels or
  /// holds zero frames.
  explicit WavReader(const std::filesystem::path& path);
  ~WavReader();
  WavReader(const WavReader&) = delete;
  WavReader& operator=(const WavReader&) = delete;
  WavReader(WavReader&& other) noexcept;
  WavReader& operator=(WavReader&& other) noexcept;

  [[nodiscard]] double sample_rate_hz() const { return sample_rate_hz_; }
  [[nodiscard]] int channel_count() const { return channel_count_; }
  [[nodiscard]] std::int64_t frame_count() const { return frame_count_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// \brief True for integer PCM files, where full scale means clipping.
  [[nodiscard]] bool is_integer_pcm() const { return integer_pcm_; }
  /// \brief True for 16-bit PCM: every sample read is exactly k / 32768 for an integer k.
  [[nodiscard]] bool is_pcm16() const { return pcm16_; }

  /// \brief Reads up to `interleaved.size() / channel_count()` frames, interleaved
  /// (frame-major), into `interleaved`; returns the number of frames read (0 at the end).
  /// Throws WavError on a read error.
  std::int64_t read(std::span<float> interleaved);
  /// \brief Moves the read position to frame `frame_index` (0 = first frame).
  void seek(std::int64_t frame_index);
  /// \brief The `bext` chunk's time fields, or empty when the file has none.
  [[nodiscard]] std::optional<BroadcastTime> broadcast_time() const;

 private:
  std::filesystem::path path_;
  sf_private_tag* file_ = nullptr;
  double sample_rate_hz_ = 0.0;
  int channel_count_ = 0;
  std::int64_t frame_count_ = 0;
  bool integer_pcm_ = false;
  // PCM16: read as shorts and scaled here, because libsndfile's own short-to-float loop is
  // scalar and costs a noticeable part of a `usbl process` run; same values bit for bit.
  bool pcm16_ = false;
  std::vector<short> pcm16_buffer_;
};

/// \brief Writer for test signals and the simulator. Clipping is enabled for PCM so
/// values beyond full scale saturate rather than wrap.
class WavWriter {
 public:
  /// \brief Throws std::invalid_argument for a bad rate/channel count or a format the
  /// container cannot hold (FLAC holds PCM16/24 only), WavError when the file cannot be
  /// created.
  WavWriter(const std::filesystem::path& path, double sample_rate_hz, int channel_count, SampleFormat format,
            Container container = Container::wav);
  ~WavWriter();
  WavWriter(const WavWriter&) = delete;
  WavWriter& operator=(const WavWriter&) = delete;

  /// \brief Appends interleaved frames (size must be a multiple of the channel count).
  void write(std::span<const double> interleaved);
  void write(std::span<const float> interleaved);
  /// \brief Writes a `bext` chunk with these time fields (WAV/RF64 only); call before the
  /// first write(). Throws WavError when libsndfile refuses it.
  void set_broadcast_time(const BroadcastTime& time);
  /// \brief Flushes and closes; called by the destructor (which swallows errors).
  void close();

 private:
  std::filesystem::path path_;
  sf_private_tag* file_ = nullptr;
  int channel_count_ = 0;
};

}  // namespace usbl::dsp
