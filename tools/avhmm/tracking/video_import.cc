#include "avhmm/tracking/video_import.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "avhmm/corpus/corpus.h"
#include "avhmm/tracking/video_audio.h"

namespace avhmm::tracking {

namespace fs = std::filesystem;

namespace {

bool is_video_name(const fs::path& p) {
  static const std::set<std::string> kExtensions = {".avi", ".mp4", ".mkv", ".mov", ".webm",
                                                    ".m4v", ".mpg", ".mpeg", ".ogv"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return kExtensions.count(ext) > 0;
}

}  // namespace

Result<std::vector<std::string>> list_videos(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const std::string& input : inputs) {
    if (fs::is_directory(input, ec)) {
      std::vector<std::string> found;
      for (const auto& entry : fs::directory_iterator(input))
        if (entry.is_regular_file() && is_video_name(entry.path())) found.push_back(entry.path().string());
      if (found.empty()) return Status::Error(input + " has no video files (.avi, .mp4, .mkv, .mov, .webm, …)");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(input, ec)) {
      files.push_back(input);
    } else {
      return Status::Error(input + ": no such file or folder");
    }
  }
  if (files.empty()) return Status::Error("no videos given");
  std::set<std::string> stems;
  for (const std::string& f : files)
    if (!stems.insert(fs::path(f).stem().string()).second)
      return Status::Error(f + ": another video has the same name " + fs::path(f).stem().string() +
                           " (utterance ids are the file names)");
  return files;
}

Status import_videos(const std::vector<std::string>& inputs, const std::string& out, bool overwrite,
                     const VideoImportOptions& options, corpus::ImportReport* report) {
  auto files = list_videos(inputs);
  if (!files.ok()) return files.status();
  corpus::CorpusInfo info;
  info.name = fs::path(out).filename().string();
  info.units = "px";
  info.source = options.source;
  info.licence = options.licence;
  info.head_motion = HeadMotion::kNone;
  info.neutral.method = corpus::NeutralMethod::kFirstLast;
  info.neutral.count = options.neutral_count;
  corpus::ImportReport local;
  std::vector<Eigen::MatrixXd> all_faces;
  std::vector<io::Audio> all_audio;
  VideoTrackOptions track_options = options.track;
  for (const std::string& file : *files) {
    auto video = track_video(file, track_options);
    if (!video.ok()) return video.status();
    const int p = video->track.num_marks(), frames = video->track.num_frames();
    if (info.utterances.empty()) {
      info.frame_rate_hz = video->frame_rate_hz;
      // Every later video must show the same marks as the first.
      track_options.tracker.num_marks = p;
      if (!options.names.empty() && static_cast<int>(options.names.size()) != p)
        return Status::Error(file + ": found " + std::to_string(p) + " marks but --names lists " +
                             std::to_string(options.names.size()));
      info.marks.dim = 2;
      for (int m = 0; m < p; ++m) info.marks.names.push_back(options.names.empty() ? "mark" + std::to_string(m + 1) : options.names[m]);
    } else if (std::abs(video->frame_rate_hz - info.frame_rate_hz) > 1e-3 * info.frame_rate_hz) {
      return Status::Error(file + ": " + std::to_string(video->frame_rate_hz) + " fps, but " + (*files)[0] + " has " +
                           std::to_string(info.frame_rate_hz) + " fps (a corpus has one frame rate)");
    }
    auto audio = extract_audio(file);
    if (!audio.ok()) return audio.status();
    double difference_s = 0;
    io::Audio fitted = fit_audio_to_frames(std::move(*audio), frames, video->frame_rate_hz, &difference_s);
    const std::string id = fs::path(file).stem().string();
    if (std::abs(difference_s) > 0.5)
      return Status::Error(file + ": its audio lasts " + std::to_string(difference_s) + " s " +
                           (difference_s > 0 ? "longer" : "shorter") + " than its " + std::to_string(frames) +
                           " video frames: audio and video do not belong together");
    if (std::abs(difference_s) > 1 / video->frame_rate_hz)
      local.notes.push_back(id + ": audio " + (difference_s > 0 ? "cut" : "padded") + " by " +
                            std::to_string(std::abs(difference_s)) + " s to the video's length");
    // The corpus layout is coordinate-major like the track: x_1..x_P, y_1..y_P.
    Eigen::MatrixXd faces = video->track.positions;
    const long missing = static_cast<long>(corpus::missing_frames(faces).size());
    for (const std::string& line : describe_losses(video->track, track_options.tracker.max_gap_frames))
      local.notes.push_back(id + ": " + line);
    corpus::UtteranceInfo ui;
    ui.id = id;
    ui.frames = frames;
    info.utterances.push_back(ui);
    local.utterances++;
    local.frames += frames;
    local.missing += missing;
    if (options.log)
      options.log(id + ": " + std::to_string(frames) + " frames, " + std::to_string(p) + " marks, " +
                  std::to_string(missing) + " missing, audio " + std::to_string(static_cast<int>(fitted.sample_rate_hz)) + " Hz");
    all_faces.push_back(std::move(faces));
    all_audio.push_back(std::move(fitted));
  }
  auto writer = corpus::CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  AVHMM_RETURN_IF_ERROR(writer->add_all_and_finish(info, all_audio, all_faces));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::tracking
