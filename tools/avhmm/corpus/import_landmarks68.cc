// Folders in grid_s1's layout → corpus: landmarks68/ID.csv (iBUG-68 points, face-api tracker,
// one row per video frame) + audio/ID.wav. GRID s1 itself (25 fps, one speaker, word
// alignments for the neutral face) and any other such folder (talking_pd: several speakers
// and frame rates, read from speakers.txt, no alignments).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/training/frame_resampling.h"
#include "avhmm/training/ibug68_layout.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

constexpr double kGridFrameRate = 25.0;
constexpr double kAlignUnitsPerSecond = 25000.0;  // GRID .align times (SOURCE.txt)

struct Segment {
  double start_s, end_s;
  std::string word;
};

Result<std::vector<Segment>> read_align(const std::string& path) {
  auto text = io::read_file(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::vector<Segment> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    double a, b;
    std::string w;
    if (!(fields >> a >> b >> w)) return Status::Error(path + ":" + std::to_string(n) + ": expected \"start end word\"");
    out.push_back({a / kAlignUnitsPerSecond, b / kAlignUnitsPerSecond, w});
  }
  if (out.empty()) return Status::Error(path + ": no segments");
  return out;
}

// Leading and trailing 'sil', shrunk by the margin where they border speech.
std::vector<std::pair<double, double>> silence_intervals(const std::vector<Segment>& segments, double margin) {
  std::vector<std::pair<double, double>> out;
  if (segments.front().word == "sil") out.emplace_back(-1.0, segments.front().end_s - margin);
  if (segments.size() > 1 && segments.back().word == "sil") out.emplace_back(segments.back().start_s + margin, 1e9);
  return out;
}

std::map<std::string, std::string> read_transcripts(const std::string& path) {
  std::map<std::string, std::string> out;
  auto text = io::read_file(path);
  if (!text.ok()) return out;  // informative only
  std::istringstream in(*text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t space = line.find(' ');
    if (space != std::string::npos) out[line.substr(0, space)] = line.substr(space + 1);
  }
  return out;
}

std::string format_rate(double hz) {
  std::ostringstream o;
  o << hz;
  return o.str();
}

// How one folder is read: what the GRID and the generic entry points differ in.
struct FolderSpec {
  std::string name, source, licence;
  std::vector<std::string> ids;
  std::map<std::string, std::pair<std::string, double>> speaker_fps;  // id → speaker, frame rate
  double frame_rate_hz = 0;  // the corpus's rate; clips at another rate are resampled to it
  bool neutral_from_silence = false;  // GRID: frames in the aligned leading/trailing 'sil'
  double silence_margin_s = 0.1;
};

// Mark columns of one landmarks68 CSV as faces (frames × marks·2), checked against the header.
Result<Eigen::MatrixXd> read_landmarks68(const std::string& csv_path, const MarkLayout& marks) {
  auto text = io::read_file(csv_path);
  if (!text.ok()) return text.status();
  auto table = io::parse_csv(strip_comment_lines(*text), csv_path);
  if (!table.ok()) return table.status();
  if (table->header.size() != 3 + 2 * 68 || table->header[1] != "frame" || table->header[3] != "x0")
    return Status::Error(csv_path + ": " + std::to_string(table->header.size()) +
                         " columns, expected t_s,frame,det_score,x0,y0..x67,y67 (139)");
  const Eigen::MatrixXd& v = table->values;
  Eigen::MatrixXd faces(v.rows(), marks.face_size());
  for (Eigen::Index f = 0; f < v.rows(); ++f) {
    if (v(f, 1) != static_cast<double>(f))
      return Status::Error(csv_path + ": row " + std::to_string(f) + " has frame " + std::to_string(v(f, 1)));
    for (int m = 0; m < marks.num_marks(); ++m) {
      faces(f, marks.column(m, 0)) = v(f, 3 + 2 * kIbug68Marks[m].ibug_index);
      faces(f, marks.column(m, 1)) = v(f, 4 + 2 * kIbug68Marks[m].ibug_index);
    }
  }
  return faces;
}

Status import_folder(const std::string& dir, const std::string& out, bool overwrite, const FolderSpec& spec,
                     ImportReport* report) {
  const fs::path root(dir);
  CorpusInfo info;
  info.name = spec.name;
  info.frame_rate_hz = spec.frame_rate_hz;
  set_ibug68_layout(&info, nullptr);
  info.neutral.method = spec.neutral_from_silence ? NeutralMethod::kUtteranceFrames : NeutralMethod::kFirstLast;
  info.source = spec.source;
  info.licence = spec.licence;
  const auto transcripts = read_transcripts((root / "transcripts.txt").string());

  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  ImportReport local;
  const double rate = spec.frame_rate_hz;
  for (const std::string& id : spec.ids) {
    const std::string csv_path = (root / "landmarks68" / (id + ".csv")).string();
    const auto& [speaker, clip_fps] = spec.speaker_fps.at(id);
    auto tracked = read_landmarks68(csv_path, info.marks);
    if (!tracked.ok()) return tracked.status();
    auto audio = io::read_audio((root / "audio" / (id + ".wav")).string());
    if (!audio.ok()) return audio.status();
    // Audio and marks must line up within one frame (read_utterance checks the same). Video
    // frames past the end of the audio (talking_pd: up to 2) have no sound to drive them.
    const double audio_s = audio->samples.size() / audio->sample_rate_hz;
    const double marks_s = tracked->rows() / clip_fps;
    Eigen::Index frames = static_cast<Eigen::Index>(std::llround(marks_s * rate));
    if (marks_s - audio_s > 1.0 / rate) {
      const auto kept = static_cast<Eigen::Index>(std::floor(audio_s * rate + 1e-9));
      local.notes.push_back(id + ": " + std::to_string(frames - kept) + " frame(s) past the end of the audio (" +
                            std::to_string(audio_s) + " s) dropped");
      frames = kept;
    }
    if (std::abs(audio_s - frames / rate) > 1.0 / rate)
      return Status::Error(id + ": audio " + std::to_string(audio_s) + " s vs marks " + std::to_string(marks_s) +
                           " s differ by more than one frame");
    if (clip_fps != rate)
      local.notes.push_back(id + ": " + std::to_string(tracked->rows()) + " frames at " + format_rate(clip_fps) +
                            " fps resampled to " + std::to_string(frames) + " at " + format_rate(rate) + " fps");
    const Eigen::MatrixXd faces = clip_fps == rate && frames == tracked->rows()
                                      ? *tracked
                                      : resample_constant_rate(*tracked, clip_fps, rate, frames);
    UtteranceInfo ui;
    ui.id = id;
    ui.speaker = speaker;
    ui.frames = static_cast<int>(frames);
    if (auto t = transcripts.find(id); t != transcripts.end()) ui.text = t->second;
    const std::vector<int> missing = missing_frames(faces);
    if (spec.neutral_from_silence) {
      auto segments = read_align((root / "align" / (id + ".align")).string());
      if (!segments.ok()) return segments.status();
      ui.neutral_frames = frames_inside(silence_intervals(*segments, spec.silence_margin_s), ui.frames, rate);
      // Only tracked frames are useful; fall back to the first tracked one.
      std::vector<int> usable;
      for (int f : ui.neutral_frames)
        if (!std::binary_search(missing.begin(), missing.end(), f)) usable.push_back(f);
      if (usable.empty()) {
        for (int f = 0; f < frames; ++f)
          if (!std::binary_search(missing.begin(), missing.end(), f)) {
            usable.push_back(f);
            break;
          }
        local.notes.push_back(id + ": no tracked frame in its silences; neutral = first tracked frame");
      }
      ui.neutral_frames = usable;
    }
    if (!missing.empty()) {
      std::string list;
      for (size_t i = 0; i < missing.size(); ++i) {
        size_t j = i;
        while (j + 1 < missing.size() && missing[j + 1] == missing[j] + 1) ++j;
        list += (list.empty() ? "" : ", ") + std::to_string(missing[i]) +
                (j > i ? "-" + std::to_string(missing[j]) : std::string());
        i = j;
      }
      local.notes.push_back(id + ": " + std::to_string(missing.size()) + " missing frame(s): " + list);
    }
    AVHMM_RETURN_IF_ERROR(writer->add(ui, *audio, info.marks, faces, false));
    local.utterances++;
    local.frames += frames;
    local.missing += static_cast<long>(missing.size());
    info.utterances.push_back(std::move(ui));
  }
  AVHMM_RETURN_IF_ERROR(writer->finish(info));
  if (report) *report = std::move(local);
  return Status::Ok();
}

// The ids of landmarks68/*.csv, sorted; `wanted` (if any) must all be there.
Result<std::vector<std::string>> folder_ids(const fs::path& root, const std::vector<std::string>& wanted, int limit) {
  std::error_code ec;
  if (!fs::is_directory(root / "landmarks68", ec) || !fs::is_directory(root / "audio", ec))
    return Status::Error(root.string() + " is not a tracked-landmarks folder: expected landmarks68/ and audio/ in it");
  std::vector<std::string> ids;
  for (const auto& entry : fs::directory_iterator(root / "landmarks68"))
    if (entry.path().extension() == ".csv") ids.push_back(entry.path().stem().string());
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) return Status::Error((root / "landmarks68").string() + " has no .csv files");
  if (!wanted.empty()) {
    for (const std::string& id : wanted)
      if (!std::binary_search(ids.begin(), ids.end(), id))
        return Status::Error((root / "landmarks68" / (id + ".csv")).string() + ": no such file (--ids)");
    return wanted;
  }
  if (limit > 0 && static_cast<int>(ids.size()) > limit) ids.resize(limit);
  return ids;
}

}  // namespace

void set_ibug68_layout(CorpusInfo* info, std::vector<int>* ibug_indices) {
  const CorpusLayout layout = ibug68_layout(info->frame_rate_hz);
  info->units = layout.units;
  info->marks = layout.marks;
  info->feature_points = layout.feature_points;
  info->reference_marks = layout.reference_marks;
  info->head_motion = layout.head_motion;
  if (ibug_indices) {
    ibug_indices->clear();
    for (const Ibug68Mark& m : kIbug68Marks) ibug_indices->push_back(m.ibug_index);
  }
}

Status import_grid(const std::string& dir, const std::string& out, bool overwrite, const GridImportOptions& options,
                   ImportReport* report) {
  if (options.neutral != "silence" && options.neutral != "first_last")
    return Status::Error("--neutral " + options.neutral + ": expected silence or first_last");
  auto ids = folder_ids(fs::path(dir), options.ids, options.limit);
  if (!ids.ok()) return ids.status();
  FolderSpec spec;
  spec.name = "grid_s1";
  spec.ids = *ids;
  for (const std::string& id : spec.ids) spec.speaker_fps[id] = {"s1", kGridFrameRate};
  spec.frame_rate_hz = kGridFrameRate;
  spec.neutral_from_silence = options.neutral == "silence";
  spec.silence_margin_s = options.silence_margin_s;
  spec.source =
      "GRID audio-visual corpus, speaker s1 (Cooke, Barker, Cunningham & Shao, JASA 120(5):2421-2424, 2006), via "
      "github.com/TVR28/LipNet @ 7cdd534e; landmarks: DERIVED, @vladmandic/face-api 1.7.15 68-point tracker "
      "(iBUG-300W indices: lips 48-67, chin 8, nose 27-35), pixels in the 360x288 frame, y down; audio: the mpg's "
      "MP2 track as 16 kHz mono. Imported from " + dir + "/SOURCE.txt";
  spec.licence =
      "GRID: described by its authors as freely available for research use; Zenodo record 3625687 as CC BY 4.0 "
      "(both seen only as third-party statements, see SOURCE.txt). Cite the JASA paper. Landmarks: derived data "
      "(face-api is MIT licensed).";
  return import_folder(dir, out, overwrite, spec, report);
}

Status import_landmarks68(const std::string& dir, const std::string& out, bool overwrite,
                          const Landmarks68ImportOptions& options, ImportReport* report) {
  const fs::path root(dir);
  auto ids = folder_ids(root, options.ids, 0);
  if (!ids.ok()) return ids.status();
  FolderSpec spec;
  spec.ids = *ids;
  spec.name = options.name.empty() ? root.filename().string() : options.name;
  if (spec.name.empty()) spec.name = root.parent_path().filename().string();
  // speakers.txt: "id speaker fps" per line.
  const std::string speakers_path = (root / "speakers.txt").string();
  auto text = io::read_file(speakers_path);
  if (!text.ok()) return Status::Error(speakers_path + ": needed for each clip's speaker and frame rate (" +
                                       text.message() + ")");
  std::istringstream in(*text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string id, speaker;
    double fps = 0;
    if (!(fields >> id >> speaker >> fps) || !(fps > 0))
      return Status::Error(speakers_path + ":" + std::to_string(n) + ": expected \"id speaker fps\" with fps > 0");
    spec.speaker_fps[id] = {speaker, fps};
  }
  std::vector<double> rates;
  for (const std::string& id : spec.ids) {
    auto it = spec.speaker_fps.find(id);
    if (it == spec.speaker_fps.end()) return Status::Error(speakers_path + ": no line for clip " + id);
    rates.push_back(it->second.second);
  }
  std::sort(rates.begin(), rates.end());
  rates.erase(std::unique(rates.begin(), rates.end()), rates.end());
  spec.frame_rate_hz = options.frame_rate_hz;
  if (spec.frame_rate_hz <= 0) {
    if (rates.size() > 1) {
      std::string list;
      for (double r : rates) list += (list.empty() ? "" : ", ") + format_rate(r);
      return Status::Error(dir + ": the clips have different frame rates (" + list +
                           " fps); choose the corpus's rate with --frame-rate (e.g. the model's, 25)");
    }
    spec.frame_rate_hz = rates.front();
  }
  spec.source = spec.name + ": clips with tracked faces from " + dir +
                " (see its SOURCE.txt); landmarks: DERIVED, face-api 68-point tracker (iBUG-300W indices), pixels, y down";
  spec.licence = options.licence.empty() ? "see " + dir + "/SOURCE.txt" : options.licence;
  return import_folder(dir, out, overwrite, spec, report);
}

}  // namespace avhmm::corpus
