// `avhmm corpus import video`: a corpus folder (docs/corpus.md) from video files of a
// speaker with coloured marks: one utterance per video (id = file stem), its marks tracked
// (video_tracking.h), its sound track extracted at the native rate and fitted to the frames.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/tracking/video_tracking.h"

namespace avhmm::tracking {

struct VideoImportOptions {
  VideoTrackOptions track;
  std::vector<std::string> names;  // mark names; default mark1..markP
  int neutral_count = 3;           // neutral face: the first and last frames of each video
  std::string source, licence;
  std::function<void(const std::string&)> log;  // one line per video as it is done
};

// The files of `inputs` (each a video file or a folder of them: .avi .mp4 .mkv .mov .webm
// .m4v .mpg .mpeg .ogv), sorted by name within a folder; fails on none or duplicate stems.
Result<std::vector<std::string>> list_videos(const std::vector<std::string>& inputs);

Status import_videos(const std::vector<std::string>& inputs, const std::string& out, bool overwrite,
                     const VideoImportOptions& options, corpus::ImportReport* report);

}  // namespace avhmm::tracking
