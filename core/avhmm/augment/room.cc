#include "avhmm/augment/room.h"

#include <cmath>
#include <string>

#include "avhmm/augment/convolution.h"
#include "avhmm/augment/noise.h"
#include "avhmm/common/random.h"

namespace avhmm {

Status validate_room_options(const RoomOptions& o) {
  if (!(o.rt60_s >= 0.05 && o.rt60_s <= 3.0))
    return Status::Error("room: rt60 " + std::to_string(o.rt60_s) + " s, expected 0.05..3");
  if (!(o.drr_db >= -20 && o.drr_db <= 30))
    return Status::Error("room: drr " + std::to_string(o.drr_db) + " dB, expected -20..30");
  if (!(o.sample_rate_hz >= 1000 && o.sample_rate_hz <= 192000))
    return Status::Error("room: sample rate " + std::to_string(o.sample_rate_hz) + " Hz, expected 1000..192000");
  return Status::Ok();
}

Result<std::vector<double>> room_impulse_response(const RoomOptions& o) {
  AVHMM_RETURN_IF_ERROR(validate_room_options(o));
  const int length = static_cast<int>(std::lround(o.rt60_s * o.sample_rate_hz));
  const int start = std::max(1, static_cast<int>(std::lround(0.002 * o.sample_rate_hz)));
  std::vector<double> h(static_cast<size_t>(std::max(length, start + 1)), 0.0);
  h[0] = 1.0;
  Random random(o.seed);
  const double decay = 3.0 * std::log(10.0) / (o.rt60_s * o.sample_rate_hz);
  double tail = 0;
  for (size_t k = static_cast<size_t>(start); k < h.size(); ++k) {
    h[k] = random.normal() * std::exp(-decay * static_cast<double>(k));
    tail += h[k] * h[k];
  }
  const double g = std::sqrt(std::pow(10.0, -o.drr_db / 10.0) / tail);
  for (size_t k = static_cast<size_t>(start); k < h.size(); ++k) h[k] *= g;
  return h;
}

Result<std::vector<float>> reverberate(const std::vector<float>& x, const RoomOptions& options) {
  std::vector<double> h;
  AVHMM_ASSIGN(h, room_impulse_response(options));
  std::vector<float> y = convolve(x, h, 0);
  const double before = mean_square(x), after = mean_square(y);
  if (after > 0) {
    const float gain = static_cast<float>(std::sqrt(before / after));
    for (float& v : y) v *= gain;
  }
  return y;
}

}  // namespace avhmm
