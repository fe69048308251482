// `avhmm corpus import video --landmarks mesh`: a corpus folder (docs/corpus.md) from plain
// talking-head videos (no painted marks). The MediaPipe face mesh runs on every decoded frame
// in headless Chromium (tools/track/mesh_landmarks.mjs, spawned with node); its vertices are
// mapped to the marks the iBUG-68 importers write by the core's face_mesh_marks.h, which a
// page uses too (set_ibug68_layout: upper_lip_inner_mid, lower_lip_inner_mid, …; the nose as
// reference marks, similarity head motion), so a corpus from video has the layout of one from ../shared/data/grid_s1/landmarks68. One utterance per
// video (id = file stem); its sound track is extracted with ffmpeg as mono at the corpus's
// sample rate. Frames without a face are missing (NaN) rows.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/corpus/importers.h"

namespace avhmm::corpus {

struct MeshVideoImportOptions {
  std::string tracker_script;     // tools/track/mesh_landmarks.mjs (the CLI passes its checkout's)
  std::string node = "node";      // the node executable that runs it
  // The mesh's attention model, which refines the lip and eye contours (refineLandmarks): on
  // GRID s1 its inner-lip opening follows face-api's more closely than the plain mesh's.
  bool refine_lips = true;
  // Frames resampled to this constant rate (ffmpeg's fps filter, before tracking); 0 = the
  // video's own. A video whose frame times wander (more than a quarter frame off t_0 + f /
  // its average rate: phones, browser recordings, frames dropped) is then resampled after
  // tracking onto the constant grid k / R from its first frame, R = average_frame_rate of its
  // times (frame_resampling.h; the corpus's rate when an earlier video set it), with the core's
  // resample_tracked_frames (linear between frames up to 1.5 / R apart; over wider gaps the
  // frames are missing: NaN rows, as frames without a face). One line per video says what was
  // done (ImportReport::notes).
  double frame_rate_hz = 0;
  double sample_rate_hz = 16000;  // corpus audio rate (GRID's and the shipped model's); 0 = the video's own
  // A video with a larger fraction of frames without a face fails (naming the frames);
  // fewer are kept as missing rows.
  double max_missing_fraction = 0.25;
  // Neutral face: those of the first and last this many frames that have a face (if none
  // has, the first and last this many that do).
  int neutral_count = 3;
  std::string landmarks_dir;  // keep the tracker's CSVs (ID.mesh.csv) here; default: a temporary folder
  std::string name;           // corpus name (default: the output folder's name)
  std::string source, licence;
  std::function<void(const std::string&)> log;  // progress lines
};

// One CSV of mesh_landmarks.mjs.
struct MeshTrack {
  double frame_rate_hz = 0;
  int width = 0, height = 0;
  // [T, P·2] in the layout of set_ibug68_layout (x of every mark, then y); NaN rows where
  // no face was found.
  Eigen::MatrixXd faces;
  // [T] each frame's time from the first frame's (s): the t_s column, f / fps in a CSV
  // without it (written before the column was).
  std::vector<double> times_s;
};

// Reads and checks a mesh_landmarks.mjs CSV (comment line with fps, header
// frame,t_s,face,x0,y0,z0..x467,y467,z467 — or without t_s —, frames counting 0, 1, …, times
// increasing) and maps it to the marks
// with the core's face_mesh_to_marks (training/face_mesh_marks.h), as a page does in wasm.
Result<MeshTrack> read_mesh_track(const std::string& csv_path);

// Tracks every video (files or folders of them, as tracking::list_videos), then writes the
// corpus atomically. Fails with a message naming the video for: node, Chromium or ffmpeg
// missing; a video that does not decode; too many frames without a face; audio that does
// not belong to the video.
Status import_videos_mesh(const std::vector<std::string>& inputs, const std::string& out, bool overwrite,
                          const MeshVideoImportOptions& options, ImportReport* report);

}  // namespace avhmm::corpus
