// Generic import (docs/corpus.md, "Importing other data"): DIR/ID.wav + DIR/ID.csv with
// NAME_x, NAME_y[, NAME_z] columns in any order.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

// The marks of a header: names in order of first appearance, and the dimension.
Result<MarkLayout> layout_of(const std::vector<std::string>& header, const std::string& path) {
  MarkLayout layout;
  bool has_z = false;
  for (const std::string& h : header) {
    if (h == "frame" || h == "t_s") continue;
    if (h.size() < 3 || h[h.size() - 2] != '_' || (h.back() != 'x' && h.back() != 'y' && h.back() != 'z'))
      return Status::Error(path + ": column \"" + h + "\" is not frame, t_s or NAME_x / NAME_y / NAME_z");
    const std::string name = h.substr(0, h.size() - 2);
    if (h.back() == 'z') has_z = true;
    if (layout.find(name) < 0) layout.names.push_back(name);
  }
  if (layout.names.empty()) return Status::Error(path + ": no mark columns (NAME_x, NAME_y …)");
  layout.dim = has_z ? 3 : 2;
  return layout;
}

}  // namespace

Status import_csv(const std::string& dir, const std::string& out, bool overwrite, const CsvImportOptions& options,
                  ImportReport* report) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + " is not a folder");
  if (!(options.frame_rate_hz > 0 && options.frame_rate_hz <= 1000))
    return Status::Error("--frame-rate " + std::to_string(options.frame_rate_hz) + " is not in (0, 1000]");
  std::vector<std::string> ids;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".csv") ids.push_back(entry.path().stem().string());
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) return Status::Error(dir + " has no ID.csv mark files");

  CorpusInfo info;
  info.name = fs::path(dir).filename().string();
  info.frame_rate_hz = options.frame_rate_hz;
  info.units = options.units;
  info.source = options.source;
  info.licence = options.licence;
  info.reference_marks = options.reference_marks;
  ImportReport local;
  std::vector<Eigen::MatrixXd> all_faces;
  std::vector<io::Audio> all_audio;
  for (const std::string& id : ids) {
    const std::string path = (fs::path(dir) / (id + ".csv")).string();
    auto text = io::read_file(path);
    if (!text.ok()) return text.status();
    auto table = io::parse_csv(strip_comment_lines(*text), path);
    if (!table.ok()) return table.status();
    auto layout = layout_of(table->header, path);
    if (!layout.ok()) return layout.status();
    if (info.utterances.empty()) {
      info.marks = *layout;
    } else if (layout->names != info.marks.names || layout->dim != info.marks.dim) {
      return Status::Error(path + ": its marks differ from those of " + info.utterances.front().id +
                           ".csv (every file must have the same marks)");
    }
    const MarkLayout& marks = info.marks;
    const Eigen::Index frames = table->values.rows();
    if (frames == 0) return Status::Error(path + ": no frames");
    Eigen::MatrixXd faces(frames, marks.face_size());
    static const char* const kAxis[] = {"_x", "_y", "_z"};
    for (int m = 0; m < marks.num_marks(); ++m)
      for (int a = 0; a < marks.dim; ++a) {
        const std::string column = marks.names[m] + kAxis[a];
        const auto it = std::find(table->header.begin(), table->header.end(), column);
        if (it == table->header.end()) return Status::Error(path + ": column " + column + " is missing");
        faces.col(marks.column(m, a)) = table->values.col(it - table->header.begin());
      }
    const auto frame_col = std::find(table->header.begin(), table->header.end(), "frame");
    if (frame_col != table->header.end())
      for (Eigen::Index f = 0; f < frames; ++f)
        if (table->values(f, frame_col - table->header.begin()) != static_cast<double>(f))
          return Status::Error(path + ": row " + std::to_string(f + 2) + ": frame column is not 0, 1, 2, …");
    auto audio = io::read_audio((fs::path(dir) / (id + ".wav")).string());
    if (!audio.ok()) return audio.status();
    const double audio_s = audio->samples.size() / audio->sample_rate_hz, marks_s = frames / options.frame_rate_hz;
    if (std::abs(audio_s - marks_s) > 1.0 / options.frame_rate_hz)
      return Status::Error(id + ".wav lasts " + std::to_string(audio_s) + " s but " + id + ".csv has " +
                           std::to_string(frames) + " frames = " + std::to_string(marks_s) + " s at " +
                           std::to_string(options.frame_rate_hz) + " fps: they must agree within one frame");
    UtteranceInfo ui;
    ui.id = id;
    ui.frames = static_cast<int>(frames);
    const long missing = static_cast<long>(missing_frames(faces).size());
    if (missing) local.notes.push_back(id + ": " + std::to_string(missing) + " missing frame(s)");
    local.utterances++;
    local.frames += frames;
    local.missing += missing;
    info.utterances.push_back(std::move(ui));
    all_faces.push_back(std::move(faces));
    all_audio.push_back(std::move(*audio));
  }
  for (const std::string& r : info.reference_marks)
    if (info.marks.find(r) < 0) return Status::Error("--reference " + r + " is not one of the marks");
  std::string motion = options.head_motion.empty() ? (info.reference_marks.empty() ? "none" : "similarity")
                                                   : options.head_motion;
  auto m = parse_head_motion(motion);
  if (!m.ok()) return Status::Error("--head-motion: " + m.message());
  info.head_motion = *m;
  if (options.neutral == "first_last") {
    info.neutral.method = NeutralMethod::kFirstLast;
    info.neutral.count = options.neutral_count;
  } else if (options.neutral.rfind("frame:", 0) == 0) {
    const std::string spec = options.neutral.substr(6);
    const size_t colon = spec.rfind(':');
    if (colon == std::string::npos) return Status::Error("--neutral " + options.neutral + ": expected frame:ID:INDEX");
    info.neutral.method = NeutralMethod::kFrame;
    info.neutral.utterance = spec.substr(0, colon);
    char* end = nullptr;
    const long f = std::strtol(spec.c_str() + colon + 1, &end, 10);
    if (*end != '\0' || f < 0) return Status::Error("--neutral " + options.neutral + ": INDEX is not a frame number");
    info.neutral.frame = static_cast<int>(f);
  } else {
    return Status::Error("--neutral " + options.neutral + ": expected first_last or frame:ID:INDEX");
  }
  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  AVHMM_RETURN_IF_ERROR(writer->add_all_and_finish(info, all_audio, all_faces));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
