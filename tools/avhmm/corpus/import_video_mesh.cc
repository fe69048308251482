#include "avhmm/corpus/import_video_mesh.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <sstream>

#include "avhmm/corpus/corpus.h"
#include "avhmm/io/run_program.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/tracking/video_audio.h"
#include "avhmm/tracking/video_import.h"
#include "avhmm/training/face_mesh_marks.h"
#include "avhmm/training/frame_resampling.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;
using io::last_line;
using io::ProgramRun;
using io::run_program;

namespace {

constexpr int kTrackerMissingTool = 3;  // mesh_landmarks.mjs exit codes
constexpr int kTrackerNoBrowser = 4;

std::string frame_list(const std::vector<int>& frames) {
  std::string list;
  for (size_t i = 0; i < frames.size(); ++i) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    list += (list.empty() ? "" : ", ") + std::to_string(frames[i]) + (j > i ? "-" + std::to_string(frames[j]) : "");
    i = j;
  }
  return list;
}

// "key=value" fields of the tracker's first comment line.
std::map<std::string, std::string> comment_fields(const std::string& text) {
  std::map<std::string, std::string> out;
  const std::string line = text.substr(0, text.find('\n'));
  if (line.rfind("# mesh_landmarks", 0) != 0) return out;
  std::istringstream in(line);
  std::string token;
  while (in >> token)
    if (const size_t eq = token.find('='); eq != std::string::npos) out[token.substr(0, eq)] = token.substr(eq + 1);
  return out;
}

// The video's sound track as mono at `rate_hz` (0: its own), 16-bit as the GRID wavs were made.
Result<io::Audio> extract_audio_at(const std::string& video, double rate_hz) {
  std::string temp = (fs::temp_directory_path() / "avhmm-mesh-audio-XXXXXX.wav").string();
  const int fd = mkstemps(temp.data(), 4);
  if (fd < 0) return Status::Error("cannot create a temporary file for the audio of " + video);
  close(fd);
  std::vector<std::string> args = {"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", video, "-map", "0:a:0", "-vn", "-ac", "1"};
  if (rate_hz > 0) args.insert(args.end(), {"-ar", std::to_string(static_cast<long>(std::lround(rate_hz)))});
  args.insert(args.end(), {"-map_metadata", "-1", "-bitexact", "-c:a", "pcm_s16le", "-f", "wav", temp});
  const ProgramRun r = run_program(args);
  std::error_code ec;
  if (r.not_found || r.exit_code != 0) {
    fs::remove(temp, ec);
    if (r.not_found) return Status::Error("ffmpeg is not installed (Debian: apt-get install ffmpeg); it extracts the audio of " + video);
    if (r.stderr_text.find("matches no streams") != std::string::npos)
      return Status::Error(video + ": the video has no audio stream");
    // ffmpeg names the input when it cannot open it at all ("V: Invalid data found …").
    if (r.stderr_text.find(video + ": ") != std::string::npos || r.stderr_text.find("moov atom not found") != std::string::npos)
      return Status::Error(video + ": not a video ffmpeg can decode: " + last_line(r.stderr_text));
    return Status::Error(video + ": ffmpeg could not extract its audio: " + last_line(r.stderr_text));
  }
  auto audio = io::read_audio(temp);
  fs::remove(temp, ec);
  if (!audio.ok()) return Status::Error(video + ": its audio track: " + audio.message());
  return audio;
}

// Runs the tracker once on all videos (one Chromium for all of them).
Status run_tracker(const MeshVideoImportOptions& options, const std::vector<std::string>& videos,
                   const std::vector<std::string>& csvs) {
  std::error_code ec;
  if (options.tracker_script.empty() || !fs::is_regular_file(options.tracker_script, ec))
    return Status::Error("the face-mesh tracker " + (options.tracker_script.empty() ? std::string("(no path)") : options.tracker_script) +
                         " is missing (tools/track/mesh_landmarks.mjs of the checkout; AVHMM_MESH_TRACKER overrides)");
  std::vector<std::string> args = {options.node, options.tracker_script};
  if (options.refine_lips) args.push_back("--refine");
  if (options.frame_rate_hz > 0) {
    std::ostringstream rate;
    rate << options.frame_rate_hz;
    args.insert(args.end(), {"--frame-rate", rate.str()});
  }
  for (size_t i = 0; i < videos.size(); ++i) args.insert(args.end(), {videos[i], "-o", csvs[i]});
  const ProgramRun r = run_program(args, [&](const std::string& line) {
    if (options.log && line.rfind("mesh_landmarks:", 0) != 0) options.log("  " + line);
  });
  if (r.not_found)
    return Status::Error(options.node + " is not installed (Debian: apt-get install nodejs); it runs the face mesh (" +
                         options.tracker_script + ")");
  if (r.exit_code == 0) return Status::Ok();
  std::string reason = last_line(r.stderr_text);
  if (reason.rfind("mesh_landmarks: ", 0) == 0) reason.erase(0, 16);
  if (r.exit_code == kTrackerMissingTool || r.exit_code == kTrackerNoBrowser) return Status::Error(reason);
  return Status::Error("the face-mesh tracker failed (exit " + std::to_string(r.exit_code) + "): " + reason);
}

}  // namespace

Result<MeshTrack> read_mesh_track(const std::string& csv_path) {
  auto text = io::read_file(csv_path);
  if (!text.ok()) return text.status();
  const auto fields = comment_fields(*text);
  MeshTrack track;
  try {
    track.frame_rate_hz = std::stod(fields.at("fps"));
    track.width = std::stoi(fields.at("width"));
    track.height = std::stoi(fields.at("height"));
  } catch (const std::exception&) {
    return Status::Error(csv_path + ": the first line must be \"# mesh_landmarks width=W height=H fps=R …\" "
                         "(written by tools/track/mesh_landmarks.mjs)");
  }
  if (!(track.frame_rate_hz > 0)) return Status::Error(csv_path + ": fps " + fields.at("fps") + " is not a frame rate");
  auto table = io::parse_csv(strip_comment_lines(*text), csv_path);
  if (!table.ok()) return table.status();
  const std::vector<std::string>& h = table->header;
  const bool timed = h.size() == 3 + 3 * kFaceMeshVertices && h.size() > 3 && h[1] == "t_s";
  const Eigen::Index face_column = timed ? 2 : 1;
  if (h.size() != static_cast<size_t>(face_column + 1 + 3 * kFaceMeshVertices) || h[0] != "frame" ||
      h[face_column] != "face" || h[face_column + 1] != "x0")
    return Status::Error(csv_path + ": " + std::to_string(h.size()) +
                         " columns, expected frame,t_s,face,x0,y0,z0..x467,y467,z467 (1407; or 1406 without t_s)");
  // The vertices, NaN in the frames the tracker found no face in (face = 0), to the core's mapping.
  const Eigen::MatrixXd& v = table->values;
  Eigen::MatrixXd vertices = v.rightCols(3 * kFaceMeshVertices);
  for (Eigen::Index f = 0; f < v.rows(); ++f) {
    if (v(f, 0) != static_cast<double>(f))
      return Status::Error(csv_path + ": row " + std::to_string(f) + " has frame " + std::to_string(v(f, 0)));
    if (v(f, face_column) == 0) vertices.row(f).setConstant(std::nan(""));
    const double t = timed ? v(f, 1) : static_cast<double>(f) / track.frame_rate_hz;
    if (!std::isfinite(t) || (f > 0 && !(t > track.times_s.back())))
      return Status::Error(csv_path + ": frame " + std::to_string(f) + " has time " + std::to_string(t) +
                           " s, expected finite times increasing from frame to frame");
    track.times_s.push_back(t);
  }
  auto faces = face_mesh_to_marks(vertices);
  if (!faces.ok()) return Status::Error(csv_path + ": " + faces.message());
  track.faces = std::move(faces).value();
  for (Eigen::Index f = 0; f < v.rows(); ++f)
    if (v(f, face_column) != 0 && !track.faces.row(f).allFinite())
      return Status::Error(csv_path + ": frame " + std::to_string(f) + " has a face but non-finite coordinates");
  if (track.faces.rows() == 0) return Status::Error(csv_path + ": no frames");
  return track;
}

Status import_videos_mesh(const std::vector<std::string>& inputs, const std::string& out, bool overwrite,
                          const MeshVideoImportOptions& options, ImportReport* report) {
  if (!(options.max_missing_fraction >= 0 && options.max_missing_fraction <= 1))
    return Status::Error("--max-missing " + std::to_string(options.max_missing_fraction) + ": expected a fraction in [0, 1]");
  if (options.frame_rate_hz < 0) return Status::Error("--frame-rate must be positive (or 0: the video's own)");
  if (options.sample_rate_hz < 0) return Status::Error("--sample-rate must be positive (or 0: the video's own)");
  auto files = tracking::list_videos(inputs);
  if (!files.ok()) return files.status();
  for (const std::string& f : *files) {
    std::error_code ec;
    if (fs::file_size(f, ec) == 0 || ec) return Status::Error(f + ": empty or unreadable file, not a video");
  }
  // The tracker's CSVs: kept where asked, else in a temporary folder removed at the end.
  std::string csv_dir = options.landmarks_dir;
  bool remove_csv_dir = false;
  if (csv_dir.empty()) {
    std::string pattern = (fs::temp_directory_path() / "avhmm-mesh-XXXXXX").string();
    if (!mkdtemp(pattern.data())) return Status::Error("cannot create a temporary folder for the face-mesh landmarks");
    csv_dir = pattern;
    remove_csv_dir = true;
  } else {
    std::error_code ec;
    fs::create_directories(csv_dir, ec);
    if (ec) return Status::Error(csv_dir + ": cannot create the landmarks folder: " + ec.message());
  }
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } cleanup{remove_csv_dir ? csv_dir : std::string()};

  std::vector<std::string> ids, csvs;
  for (const std::string& f : *files) {
    ids.push_back(fs::path(f).stem().string());
    csvs.push_back((fs::path(csv_dir) / (ids.back() + ".mesh.csv")).string());
  }
  // The output folder and the sound tracks first: they fail before minutes of tracking.
  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  std::vector<io::Audio> audio_tracks;
  for (const std::string& file : *files) {
    auto audio = extract_audio_at(file, options.sample_rate_hz);
    if (!audio.ok()) return audio.status();
    audio_tracks.push_back(std::move(*audio));
  }
  if (options.log) options.log("tracking the face mesh in " + std::to_string(files->size()) + " video(s)");
  AVHMM_RETURN_IF_ERROR(run_tracker(options, *files, csvs));

  CorpusInfo info;
  info.name = options.name.empty() ? fs::path(out).filename().string() : options.name;
  set_ibug68_layout(&info, nullptr);
  // Neutral face per utterance: the core's neutral_frames_with_face (face_mesh_marks.h).
  info.neutral.method = NeutralMethod::kUtteranceFrames;
  info.source = options.source.empty()
                    ? "videos tracked with the MediaPipe face mesh (@mediapipe/face_mesh, tools/track/mesh_landmarks.mjs); "
                      "mesh vertices as the iBUG-300W points of the GRID importer, pixels, y down"
                    : options.source;
  info.licence = options.licence;
  ImportReport local;
  std::vector<Eigen::MatrixXd> all_faces;
  std::vector<io::Audio> all_audio;
  for (size_t i = 0; i < files->size(); ++i) {
    const std::string& file = (*files)[i];
    auto track = read_mesh_track(csvs[i]);
    if (!track.ok()) return Status::Error(file + ": " + track.message());
    // Frame times that wander: onto a constant grid (import_video_mesh.h, frame_rate_hz).
    std::string timing;
    std::vector<int> gaps;  // grid frames missing because no frame was decoded near them
    {
      const double nominal = track->frame_rate_hz;
      const std::vector<double>& t = track->times_s;
      double worst = 0;
      for (size_t f = 0; f < t.size(); ++f) worst = std::max(worst, std::abs(t[f] - t[0] - f / nominal));
      const int decoded = static_cast<int>(t.size());
      char line[400];
      if (worst <= 0.25 / nominal || t.size() < 2) {
        std::snprintf(line, sizeof line, "%s: %d frames at a constant %.6g fps%s: not resampled", ids[i].c_str(), decoded, nominal,
                      options.frame_rate_hz > 0 ? " (--frame-rate)" : "");
      } else {
        double rate = info.frame_rate_hz;
        if (i == 0) {
          auto average = average_frame_rate(t);
          if (!average.ok()) return Status::Error(file + ": " + average.message());
          rate = *average;
        }
        const double max_gap = 1.5 / rate;
        const auto count = static_cast<Eigen::Index>(std::floor((t.back() - t.front()) * rate + 0.5)) + 1;
        std::vector<double> from_first(t.size());
        for (size_t f = 0; f < t.size(); ++f) from_first[f] = t[f] - t.front();
        auto faces = resample_tracked_frames(from_first, track->faces, rate, max_gap, count);
        if (!faces.ok()) return Status::Error(file + ": " + faces.message());
        // The grid frames that fall in a gap (no decoded frame within max_gap on both sides).
        size_t j = 0;
        for (Eigen::Index k = 0; k < count; ++k) {
          const double tau = k / rate;
          while (j + 1 < from_first.size() && from_first[j + 1] <= tau) ++j;
          const bool exact = std::abs(from_first[j] - tau) < 1e-9;
          if (!exact && (j + 1 >= from_first.size() || from_first[j + 1] - from_first[j] > max_gap)) gaps.push_back(static_cast<int>(k));
        }
        std::snprintf(line, sizeof line,
                      "%s: variable frame rate (%d frames over %.3f s, up to %.3f s off a constant %.6g fps): resampled to "
                      "%.6g fps, %s (%d frames)",
                      ids[i].c_str(), decoded, t.back() - t.front(), worst, nominal, rate,
                      i > 0 ? "the corpus's" : "its average", static_cast<int>(count));
        timing = line;
        if (!gaps.empty())
          timing += "; " + std::to_string(gaps.size()) + " frame(s) in gaps are missing: " + frame_list(gaps);
        track->faces = std::move(faces).value();
        track->frame_rate_hz = rate;
      }
      if (timing.empty()) timing = line;
    }
    local.notes.push_back(timing);
    const int frames = static_cast<int>(track->faces.rows());
    if (i == 0) {
      info.frame_rate_hz = track->frame_rate_hz;
    } else if (std::abs(track->frame_rate_hz - info.frame_rate_hz) > 1e-3 * info.frame_rate_hz) {
      return Status::Error(file + ": " + std::to_string(track->frame_rate_hz) + " fps, but " + (*files)[0] + " has " +
                           std::to_string(info.frame_rate_hz) + " fps (a corpus has one frame rate)");
    }
    const std::vector<int> missing = missing_frames(track->faces);
    if (static_cast<int>(missing.size()) == frames || missing.size() > options.max_missing_fraction * frames)
      return Status::Error(file + ": no face found in " + std::to_string(missing.size()) + " of " + std::to_string(frames) +
                           " frames (" + std::to_string(static_cast<int>(std::lround(100.0 * missing.size() / frames))) +
                           "%; at most " + std::to_string(static_cast<int>(std::lround(100 * options.max_missing_fraction))) +
                           "% allowed, --max-missing): frames " + frame_list(missing) +
                           "; the face must be visible, roughly frontal and not too small");
    std::vector<int> no_face;
    std::set_difference(missing.begin(), missing.end(), gaps.begin(), gaps.end(), std::back_inserter(no_face));
    if (!no_face.empty())
      local.notes.push_back(ids[i] + ": no face in " + std::to_string(no_face.size()) + " frame(s): " + frame_list(no_face));
    io::Audio* audio = &audio_tracks[i];
    // Kept as it is when it lasts as long as the frames to within one (as the GRID wavs);
    // cut or padded to the video when longer off, refused when it cannot belong to it.
    const double rate = track->frame_rate_hz;
    const double difference_s = audio->samples.size() / audio->sample_rate_hz - frames / rate;
    if (std::abs(difference_s) > 0.5)
      return Status::Error(file + ": its audio lasts " + std::to_string(std::abs(difference_s)) + " s " +
                           (difference_s > 0 ? "longer" : "shorter") + " than its " + std::to_string(frames) +
                           " video frames: audio and video do not belong together");
    io::Audio fitted = std::move(*audio);
    if (std::abs(difference_s) > 1 / rate) {
      double ignored = 0;
      fitted = tracking::fit_audio_to_frames(std::move(fitted), frames, rate, &ignored);
      local.notes.push_back(ids[i] + ": audio " + (difference_s > 0 ? "cut" : "padded") + " by " +
                            std::to_string(std::abs(difference_s)) + " s to the video's length");
    }
    UtteranceInfo ui;
    ui.id = ids[i];
    ui.frames = frames;
    ui.neutral_frames = neutral_frames_with_face(frames, missing, std::max(options.neutral_count, 1));
    info.utterances.push_back(ui);
    local.utterances++;
    local.frames += frames;
    local.missing += static_cast<long>(missing.size());
    if (options.log)
      options.log(ids[i] + ": " + std::to_string(frames) + " frames at " + std::to_string(rate) + " fps, " +
                  std::to_string(no_face.size()) + " without a face" +
                  (gaps.empty() ? std::string() : ", " + std::to_string(gaps.size()) + " in gaps") + ", audio " +
                  std::to_string(static_cast<int>(fitted.sample_rate_hz)) + " Hz");
    all_faces.push_back(std::move(track->faces));
    all_audio.push_back(std::move(fitted));
  }
  AVHMM_RETURN_IF_ERROR(writer->add_all_and_finish(info, all_audio, all_faces));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
