// The sound track of a video file at its native sample rate, by running Debian's `ffmpeg`
// (no resampling; channels are averaged by read_audio as for any other file).
#pragma once

#include <string>

#include "avhmm/common/result.h"
#include "avhmm/io/audio_file.h"

namespace avhmm::tracking {

// Fails naming the file when it has no audio stream, ffmpeg is missing or decoding fails.
Result<io::Audio> extract_audio(const std::string& video_path);

// `audio` cut or zero-padded to exactly `frames` video frames at `frame_rate_hz`, so that a
// corpus entry's audio and marks agree; `*difference_s` gets audio length minus video length.
io::Audio fit_audio_to_frames(io::Audio audio, int frames, double frame_rate_hz, double* difference_s);

}  // namespace avhmm::tracking
