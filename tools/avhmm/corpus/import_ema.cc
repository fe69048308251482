// Haskins IEEE EMA → corpus: 3-D lip, lip-corner and jaw sensors at 100 Hz, resampled to
// the video frame rate.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

constexpr double kEmaRate = 100.0;

// Sensor → mark name and MPEG-4 FP. UL/LL sit on the vermilion midline (≈ outer lip
// mid-points), ML on the subject's left lip corner, JAW on the lower incisors.
struct Sensor {
  const char* sensor;
  const char* mark;
  const char* feature_point;
};
constexpr Sensor kSensors[] = {
    {"UL", "upper_lip_outer_mid", "8.1"}, {"LL", "lower_lip_outer_mid", "8.2"}, {"ML", "lip_corner_left", "8.3"},
    {"JAW", "jaw_incisor", ""},           {"JAWL", "jaw_left", ""},            {"TT", "tongue_tip", "6.1"},
    {"TB", "tongue_body", ""},            {"TR", "tongue_rear", ""},
};

const Sensor* find_sensor(const std::string& name) {
  for (const Sensor& s : kSensors)
    if (name == s.sensor) return &s;
  return nullptr;
}

Result<std::vector<std::pair<double, std::string>>> read_lab(const std::string& path, std::vector<double>* ends) {
  auto text = io::read_file(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::vector<std::pair<double, std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    double a, b;
    std::string label;
    if (f >> a >> b >> label) {
      out.emplace_back(a, label);
      ends->push_back(b);
    }
  }
  if (out.empty()) return Status::Error(path + ": no labels");
  return out;
}

// [1 2 1]/4 smoothing (edges replicated), then linear interpolation at t = f / rate.
Eigen::VectorXd resample_track(const Eigen::VectorXd& x, double rate, int frames) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd s(n);
  for (Eigen::Index i = 0; i < n; ++i)
    s(i) = 0.25 * x(std::max<Eigen::Index>(i - 1, 0)) + 0.5 * x(i) + 0.25 * x(std::min(i + 1, n - 1));
  Eigen::VectorXd out(frames);
  for (int f = 0; f < frames; ++f) {
    const double pos = f / rate * kEmaRate;
    const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(pos), n - 1);
    const double w = std::min(pos - static_cast<double>(i), 1.0);
    out(f) = i + 1 < n ? (1 - w) * s(i) + w * s(i + 1) : s(n - 1);
  }
  return out;
}

}  // namespace

Status import_ema(const std::string& dir, const std::string& out, bool overwrite, const EmaImportOptions& options,
                  ImportReport* report) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + " is not a folder");
  if (!(options.frame_rate_hz > 0 && options.frame_rate_hz <= kEmaRate))
    return Status::Error("--frame-rate " + std::to_string(options.frame_rate_hz) + " must be in (0, 100] (EMA is 100 Hz)");
  std::vector<std::string> ids;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = "_ema.csv";
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      ids.push_back(name.substr(0, name.size() - suffix.size()));
  }
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) return Status::Error(dir + " has no ID_ema.csv files");

  CorpusInfo info;
  info.name = "haskins_ieee";
  info.frame_rate_hz = options.frame_rate_hz;
  info.units = "mm";
  info.marks.dim = 3;
  for (const std::string& s : options.sensors) {
    const Sensor* sensor = find_sensor(s);
    if (!sensor) return Status::Error("--sensors: unknown sensor " + s + " (UL LL ML JAW JAWL TT TB TR)");
    info.marks.names.push_back(sensor->mark);
    if (*sensor->feature_point) info.feature_points[sensor->mark] = sensor->feature_point;
  }
  info.head_motion = HeadMotion::kNone;  // EMA positions are already head-corrected
  info.neutral.method = NeutralMethod::kUtteranceFrames;
  info.source =
      "Haskins IEEE sentence EMA database (Tiede et al.), 4 sample utterances via github.com/jaekookang/"
      "Python-EMA-Viewer @ 4c09b275 and Articulatory-Data-Extractor @ 813b8c07 (see " + dir + "/SOURCE.txt). "
      "x = anterior, y = lateral (left +), z = vertical (up), mm; resampled from 100 Hz to " +
      std::to_string(options.frame_rate_hz) + " fps ([1 2 1]/4 smoothing + linear interpolation).";
  info.licence =
      "No licence file in either repository; Python-EMA-Viewer's README says the examples are redistributed under "
      "GPLv3 for demonstration. The corpus' own terms were not seen: research/demo use only.";

  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  ImportReport local;
  for (const std::string& id : ids) {
    const std::string path = (fs::path(dir) / (id + "_ema.csv")).string();
    auto text = io::read_file(path);
    if (!text.ok()) return text.status();
    auto table = io::parse_csv(strip_comment_lines(*text), path);
    if (!table.ok()) return table.status();
    std::vector<int> columns;
    std::string lacking;
    for (const std::string& s : options.sensors) {
      for (const char* axis : {"_x", "_y", "_z"}) {
        const auto it = std::find(table->header.begin(), table->header.end(), s + axis);
        if (it == table->header.end()) {
          if (lacking.find(s) == std::string::npos) lacking += (lacking.empty() ? "" : " ") + s;
          columns.push_back(-1);
        } else {
          columns.push_back(static_cast<int>(it - table->header.begin()));
        }
      }
    }
    if (!lacking.empty()) {
      local.notes.push_back(id + ": skipped, it has no " + lacking + " sensor");
      continue;
    }
    const Eigen::MatrixXd& v = table->values;
    const Eigen::Index samples = v.rows();
    if (samples < 2) return Status::Error(path + ": fewer than 2 samples");
    const int frames = static_cast<int>(std::floor((samples - 1) / kEmaRate * options.frame_rate_hz + 1e-9)) + 1;
    Eigen::MatrixXd faces(frames, info.marks.face_size());
    const int marks = info.marks.num_marks();
    std::vector<bool> bad(frames, false);
    for (int m = 0; m < marks; ++m)
      for (int a = 0; a < 3; ++a) {
        Eigen::VectorXd x = v.col(columns[m * 3 + a]);
        // NaN samples make the frames around them missing (never interpolated over).
        for (Eigen::Index i = 0; i < samples; ++i)
          if (!std::isfinite(x(i))) {
            const int f0 = static_cast<int>(std::floor((i - 1) / kEmaRate * options.frame_rate_hz));
            const int f1 = static_cast<int>(std::ceil((i + 1) / kEmaRate * options.frame_rate_hz));
            for (int f = std::max(f0, 0); f <= std::min(f1, frames - 1); ++f) bad[f] = true;
            x(i) = 0;
          }
        faces.col(info.marks.column(m, a)) = resample_track(x, options.frame_rate_hz, frames);
      }
    for (int f = 0; f < frames; ++f)
      if (bad[f]) faces.row(f).setConstant(std::nan(""));
    auto audio = io::read_audio((fs::path(dir) / (id + ".wav")).string());
    if (!audio.ok()) return audio.status();
    UtteranceInfo ui;
    ui.id = id;
    ui.frames = frames;
    ui.speaker = id.substr(0, id.find('_'));
    if (auto t = io::read_file((fs::path(dir) / (id + ".txt")).string()); t.ok()) {
      ui.text = *t;
      while (!ui.text.empty() && (ui.text.back() == '\n' || ui.text.back() == '\r')) ui.text.pop_back();
    }
    std::vector<double> ends;
    auto phones = read_lab((fs::path(dir) / (id + "_phones.lab")).string(), &ends);
    if (!phones.ok()) return phones.status();
    std::vector<std::pair<double, double>> silences;
    const auto is_silence = [](const std::string& l) { return l == "sp" || l == "sil" || l == "SIL"; };
    if (is_silence(phones->front().second)) silences.emplace_back(-1.0, ends.front() - options.silence_margin_s);
    if (phones->size() > 1 && is_silence(phones->back().second))
      silences.emplace_back(phones->back().first + options.silence_margin_s, 1e9);
    ui.neutral_frames = frames_inside(silences, frames, options.frame_rate_hz);
    if (ui.neutral_frames.empty()) ui.neutral_frames = {0, frames - 1};
    const double audio_s = audio->samples.size() / audio->sample_rate_hz, marks_s = frames / options.frame_rate_hz;
    if (std::abs(audio_s - marks_s) > 1.0 / options.frame_rate_hz)
      return Status::Error(id + ": audio " + std::to_string(audio_s) + " s vs marks " + std::to_string(marks_s) +
                           " s differ by more than one frame");
    AVHMM_RETURN_IF_ERROR(writer->add(ui, *audio, info.marks, faces, false));
    const long missing = static_cast<long>(missing_frames(faces).size());
    if (missing) local.notes.push_back(id + ": " + std::to_string(missing) + " missing frame(s)");
    local.utterances++;
    local.frames += frames;
    local.missing += missing;
    info.utterances.push_back(std::move(ui));
  }
  if (info.utterances.empty()) return Status::Error(dir + ": no utterance has all of the sensors asked for");
  AVHMM_RETURN_IF_ERROR(writer->finish(info));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
