#include "avhmm/frontend/mfcc_options.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace avhmm {
namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", v);
  return buffer;
}

Status bad(const std::string& field, double value, const std::string& expected) {
  return Status::Error("mfcc: " + field + " " + num(value) + " is invalid, expected " + expected);
}

}  // namespace

Status validate(const MfccOptions& o) {
  if (!std::isfinite(o.sample_rate_hz) || o.sample_rate_hz < 8000.0 || o.sample_rate_hz > 96000.0)
    return bad("sample_rate_hz", o.sample_rate_hz, "8000..96000 Hz");
  if (!std::isfinite(o.frame_rate_hz) || o.frame_rate_hz < 1.0 || o.frame_rate_hz > 1000.0)
    return bad("frame_rate_hz", o.frame_rate_hz, "1..1000 frames per second");
  if (!std::isfinite(o.window_length_s) || o.window_length_s < 0.0 || o.window_length_s > 1.0)
    return bad("window_length_s", o.window_length_s, "0 (two hops) or a length up to 1 s");
  const double window_s = o.window_length_s > 0 ? o.window_length_s : 2.0 / o.frame_rate_hz;
  const long window = std::lround(window_s * o.sample_rate_hz);
  if (window < 16)
    return Status::Error("mfcc: window of " + num(window_s) + " s is " + std::to_string(window) +
                         " samples at " + num(o.sample_rate_hz) + " Hz, expected at least 16");
  if (o.fft_length != 0 && (o.fft_length < window || (o.fft_length & (o.fft_length - 1)) != 0 ||
                            o.fft_length > (1 << 20)))
    return Status::Error("mfcc: fft_length " + std::to_string(o.fft_length) +
                         " is invalid, expected 0 (automatic) or a power of two >= the window (" +
                         std::to_string(window) + " samples) and <= 1048576");
  if (!std::isfinite(o.preemphasis) || o.preemphasis < 0.0 || o.preemphasis > 1.0)
    return bad("preemphasis", o.preemphasis, "0..1");
  if (o.num_mel_bins < 2 || o.num_mel_bins > 256)
    return bad("num_mel_bins", o.num_mel_bins, "2..256");
  if (!std::isfinite(o.low_freq_hz) || o.low_freq_hz < 0.0) return bad("low_freq_hz", o.low_freq_hz, ">= 0 Hz");
  if (!std::isfinite(o.high_freq_hz) || o.high_freq_hz <= o.low_freq_hz)
    return bad("high_freq_hz", o.high_freq_hz, "above low_freq_hz " + num(o.low_freq_hz) + " Hz");
  if (o.accept_band_limited_input && o.sample_rate_hz < 1.4 * o.high_freq_hz)
    return Status::Error("mfcc: sample_rate_hz " + num(o.sample_rate_hz) + " is below 1.4 times high_freq_hz " +
                         num(o.high_freq_hz) + " (band-limited input: its Nyquist frequency " + num(o.sample_rate_hz / 2) +
                         " Hz would leave too little of the filterbank's band; at least " + num(0.7 * o.high_freq_hz) +
                         " Hz)");
  if (!o.accept_band_limited_input && o.sample_rate_hz < 2.0 * o.high_freq_hz)
    return Status::Error("mfcc: sample_rate_hz " + num(o.sample_rate_hz) + " is below twice high_freq_hz " +
                         num(o.high_freq_hz) + " (the top mel edge must not exceed the Nyquist frequency " +
                         num(o.sample_rate_hz / 2) + " Hz)");
  if (o.num_ceps < 1 || o.num_ceps + 1 > o.num_mel_bins)
    return Status::Error("mfcc: num_ceps " + std::to_string(o.num_ceps) + " is invalid, expected 1.." +
                         std::to_string(o.num_mel_bins - 1) + " (c1..c_num_ceps need num_ceps + 1 <= num_mel_bins " +
                         std::to_string(o.num_mel_bins) + ")");
  if (!std::isfinite(o.lifter) || o.lifter < 0.0) return bad("lifter", o.lifter, "0 (off) or a positive L");
  if (!std::isfinite(o.energy_floor) || o.energy_floor <= 0.0)
    return bad("energy_floor", o.energy_floor, "a positive floor (the log needs it)");
  if (!std::isfinite(o.input_scale) || o.input_scale <= 0.0) return bad("input_scale", o.input_scale, "> 0");
  if (!std::isfinite(o.reference_sample_rate_hz) || o.reference_sample_rate_hz < 0.0)
    return bad("reference_sample_rate_hz", o.reference_sample_rate_hz, "0 (no rescaling) or a rate > 0");
  if (!std::isfinite(o.dither) || o.dither < 0.0) return bad("dither", o.dither, "0 (off) or a standard deviation > 0");
  if (!std::isfinite(o.warp_factor) || o.warp_factor < 0.7 || o.warp_factor > 1.4)
    return bad("warp_factor", o.warp_factor, "0.7..1.4 (1 = no warp)");
  if (o.warp_factor < 1 && o.sample_rate_hz < 2.0 * o.high_freq_hz / o.warp_factor)
    return Status::Error("mfcc: warp_factor " + num(o.warp_factor) + " reads up to " + num(o.high_freq_hz / o.warp_factor) +
                         " Hz, above the Nyquist frequency " + num(o.sample_rate_hz / 2) + " Hz");
  return Status::Ok();
}

}  // namespace avhmm
