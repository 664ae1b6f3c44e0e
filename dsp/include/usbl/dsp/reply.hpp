#pragma once
/// \file
/// \brief Description of a transponder's reply signal (from the system configuration).

#include <string>
#include <string_view>

namespace usbl::dsp {

/// \brief Reply waveform family.
enum class ReplyType {
  lfm,  ///< linear frequency sweep from f_start_hz to f_end_hz
  cw,   ///< constant-frequency tone burst at f_hz
};

[[nodiscard]] std::string_view to_string(ReplyType type);

/// \brief A reply as configured. Both types carry a Tukey (tapered-cosine) window whose
/// total tapered fraction is `taper_fraction` (half at each end; 0 = rectangular).
struct ReplySpec {
  ReplyType type = ReplyType::lfm;
  double f_start_hz = 0.0;  ///< lfm: sweep start
  double f_end_hz = 0.0;    ///< lfm: sweep end
  double f_hz = 0.0;        ///< cw: tone frequency
  double duration_s = 0.0;
  double taper_fraction = 0.2;

  /// \brief Carrier used for phase differences: the mid-band frequency.
  [[nodiscard]] double centre_frequency_hz() const;
  /// \brief Lowest and highest frequency of the occupied band (cw: f +- 1/duration).
  [[nodiscard]] double band_low_hz() const;
  [[nodiscard]] double band_high_hz() const;
  /// \brief Throws std::invalid_argument naming the bad field and value.
  void validate() const;
};

}  // namespace usbl::dsp
