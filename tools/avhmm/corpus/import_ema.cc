// EMA → corpus, in either of two layouts, resampled to the video frame rate:
//   Haskins IEEE  ID_ema.csv: 3-D lip, lip-corner, jaw and tongue sensors at 100 Hz (mm)
//   MOCHA-TIMIT   ID.ema: ASCII, 500 Hz, time + present flag + coils 1-5 x, 1-5 y, 6-10 x,
//                 6-10 y in 1/100 mm, midsagittal 2-D (coil map of MOCHAtools' MOCHAread.m)
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "avhmm/corpus/importers.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/training/frame_resampling.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;

namespace {

constexpr double kEmaRate = 100.0;    // Haskins
constexpr double kMochaRate = 500.0;  // MOCHA-TIMIT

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

// MOCHA coils by the Haskins names where they are the same place (LI, the lower incisor, is
// the jaw sensor): 0-based columns of x and y in an ID.ema row.
struct MochaCoil {
  const char* sensor;
  int x, y;
};
constexpr MochaCoil kMochaCoils[] = {
    {"UL", 4, 9}, {"LL", 5, 10}, {"JAW", 3, 8}, {"TT", 6, 11}, {"TB", 12, 17}, {"TR", 13, 18},
};

const MochaCoil* find_mocha_coil(const std::string& name) {
  for (const MochaCoil& c : kMochaCoils)
    if (name == c.sensor) return &c;
  return nullptr;
}

// An ID.ema file: whitespace-separated rows of 22 numbers [samples, 22].
Result<Eigen::MatrixXd> read_mocha_ema(const std::string& path) {
  auto text = io::read_file(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::vector<double> values;
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<double> row;
    double x;
    while (f >> x) row.push_back(x);
    if (row.empty()) continue;
    if (row.size() != 22 || !f.eof())
      return Status::Error(path + ":" + std::to_string(rows + 1) + ": expected 22 numbers (time, present flag, 20 coil coordinates), got " +
                           std::to_string(row.size()));
    values.insert(values.end(), row.begin(), row.end());
    ++rows;
  }
  if (rows < 2) return Status::Error(path + ": fewer than 2 samples");
  return Eigen::MatrixXd(Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), rows, 22));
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

// [1 2 1]/4 smoothing (edges replicated), then linear interpolation at t = f / rate, from
// samples at `source_rate`.
Eigen::VectorXd resample_track(const Eigen::VectorXd& x, double source_rate, double rate, int frames) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd s(n);
  for (Eigen::Index i = 0; i < n; ++i)
    s(i) = 0.25 * x(std::max<Eigen::Index>(i - 1, 0)) + 0.5 * x(i) + 0.25 * x(std::min(i + 1, n - 1));
  return resample_constant_rate(s, source_rate, rate, frames);
}

}  // namespace

Status import_ema(const std::string& dir, const std::string& out, bool overwrite, const EmaImportOptions& options,
                  ImportReport* report) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + " is not a folder");
  if (!(options.frame_rate_hz > 0 && options.frame_rate_hz <= kEmaRate))
    return Status::Error("--frame-rate " + std::to_string(options.frame_rate_hz) + " must be in (0, 100] (EMA is 100 Hz or more)");
  // The layout is told by the files: ID_ema.csv (Haskins) or ID.ema (MOCHA), not both.
  std::vector<std::string> haskins_ids, mocha_ids;
  const auto strip = [](const std::string& name, const std::string& suffix, std::vector<std::string>* ids) {
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      ids->push_back(name.substr(0, name.size() - suffix.size()));
  };
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    strip(name, "_ema.csv", &haskins_ids);
    strip(name, ".ema", &mocha_ids);
  }
  if (!haskins_ids.empty() && !mocha_ids.empty())
    return Status::Error(dir + " holds both Haskins ID_ema.csv and MOCHA ID.ema files, expected one layout per folder");
  const bool mocha = !mocha_ids.empty();
  std::vector<std::string> ids = mocha ? mocha_ids : haskins_ids;
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) return Status::Error(dir + " has no ID_ema.csv (Haskins) or ID.ema (MOCHA-TIMIT) files");

  CorpusInfo info;
  info.name = mocha ? "mocha_timit" : "haskins_ieee";
  info.frame_rate_hz = options.frame_rate_hz;
  info.units = "mm";
  info.marks.dim = mocha ? 2 : 3;
  for (const std::string& s : options.sensors) {
    const Sensor* sensor = find_sensor(s);
    if (!sensor) return Status::Error("--sensors: unknown sensor " + s + " (UL LL ML JAW JAWL TT TB TR)");
    if (mocha && !find_mocha_coil(s))
      return Status::Error("--sensors: MOCHA-TIMIT has no " + s + " coil (it has UL LL JAW TT TB TR; pass --sensors UL,LL,JAW)");
    info.marks.names.push_back(sensor->mark);
    if (*sensor->feature_point) info.feature_points[sensor->mark] = sensor->feature_point;
  }
  info.head_motion = HeadMotion::kNone;  // EMA positions are already head-corrected
  info.neutral.method = NeutralMethod::kUtteranceFrames;
  const std::string resampling = "resampled to " + std::to_string(options.frame_rate_hz) +
                                 " fps ([1 2 1]/4 smoothing + linear interpolation" +
                                 (mocha ? std::string(", after 5-sample means from 500 to 100 Hz).") : std::string(")."));
  if (mocha) {
    info.source =
        "MOCHA-TIMIT (Wrench, QMUC 1999), speaker fsew0, via github.com/eecqin/TongueReconstruction @ 35d8a13d "
        "(MOCHAtools demo files; see " + dir + "/SOURCE.txt). Midsagittal 2-D: x, y of the coils in mm (1/100 mm "
        "in the file); audio cut to the EMA's length; " + resampling;
    info.licence =
        "Queen Margaret University College, Copyright (c) 1999: research, educational and individual use only, not "
        "commercial; the licence file must stay with the data (LICENCE.txt in the source folder).";
  } else {
    info.source =
        "Haskins IEEE sentence EMA database (Tiede et al.), 4 sample utterances via github.com/jaekookang/"
        "Python-EMA-Viewer @ 4c09b275 and Articulatory-Data-Extractor @ 813b8c07 (see " + dir + "/SOURCE.txt). "
        "x = anterior, y = lateral (left +), z = vertical (up), mm; " + resampling;
    info.licence =
        "No licence file in either repository; Python-EMA-Viewer's README says the examples are redistributed under "
        "GPLv3 for demonstration. The corpus' own terms were not seen: research/demo use only.";
  }

  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  ImportReport local;
  const int dim = info.marks.dim;
  for (const std::string& id : ids) {
    // tracks[m * dim + a]: sensor m, axis a, at 100 Hz.
    std::vector<Eigen::VectorXd> tracks;
    if (mocha) {
      const std::string path = (fs::path(dir) / (id + ".ema")).string();
      auto v = read_mocha_ema(path);
      if (!v.ok()) return v.status();
      const Eigen::Index samples = v->rows() / 5;  // 500 → 100 Hz by means of 5
      if (samples < 2) return Status::Error(path + ": fewer than 10 samples");
      for (const std::string& s : options.sensors) {
        const MochaCoil* coil = find_mocha_coil(s);
        for (int column : {coil->x, coil->y}) {
          Eigen::VectorXd x(samples);
          for (Eigen::Index i = 0; i < samples; ++i) x(i) = v->col(column).segment(5 * i, 5).mean() / 100.0;
          tracks.push_back(std::move(x));
        }
      }
    } else {
      const std::string path = (fs::path(dir) / (id + "_ema.csv")).string();
      auto text = io::read_file(path);
      if (!text.ok()) return text.status();
      auto table = io::parse_csv(strip_comment_lines(*text), path);
      if (!table.ok()) return table.status();
      std::string lacking;
      for (const std::string& s : options.sensors) {
        for (const char* axis : {"_x", "_y", "_z"}) {
          const auto it = std::find(table->header.begin(), table->header.end(), s + axis);
          if (it == table->header.end()) {
            if (lacking.find(s) == std::string::npos) lacking += (lacking.empty() ? "" : " ") + s;
          } else {
            tracks.push_back(table->values.col(static_cast<Eigen::Index>(it - table->header.begin())));
          }
        }
      }
      if (!lacking.empty()) {
        local.notes.push_back(id + ": skipped, it has no " + lacking + " sensor");
        continue;
      }
      if (table->values.rows() < 2) return Status::Error(path + ": fewer than 2 samples");
    }
    const Eigen::Index samples = tracks.front().size();
    auto audio = io::read_audio((fs::path(dir) / (id + ".wav")).string());
    if (!audio.ok()) return audio.status();
    const double ema_s = samples / kEmaRate;  // what the EMA track covers
    if (mocha) {
      // MOCHA's EMA track stops before its audio (MOCHAread.m cuts to the shorter): so do we.
      const size_t keep = static_cast<size_t>(std::llround(ema_s * audio->sample_rate_hz));
      if (keep < audio->samples.size()) audio->samples.resize(keep);
    }
    const double audio_s = audio->samples.size() / audio->sample_rate_hz;
    if (std::abs(audio_s - ema_s) > 1.0 / options.frame_rate_hz)
      return Status::Error(id + ": audio " + std::to_string(audio_s) + " s vs EMA " + std::to_string(ema_s) +
                           " s differ by more than one frame");
    int frames = static_cast<int>(std::floor((samples - 1) / kEmaRate * options.frame_rate_hz + 1e-9)) + 1;
    // A corpus's marks span frames / rate and must match the audio within a frame (corpus.h).
    while (frames > 2 && frames / options.frame_rate_hz - audio_s > 1.0 / options.frame_rate_hz) --frames;
    Eigen::MatrixXd faces(frames, info.marks.face_size());
    const int marks = info.marks.num_marks();
    std::vector<bool> bad(frames, false);
    for (int m = 0; m < marks; ++m)
      for (int a = 0; a < dim; ++a) {
        Eigen::VectorXd x = tracks[m * dim + a];
        // NaN samples make the frames around them missing (never interpolated over).
        for (Eigen::Index i = 0; i < samples; ++i)
          if (!std::isfinite(x(i))) {
            const int f0 = static_cast<int>(std::floor((i - 1) / kEmaRate * options.frame_rate_hz));
            const int f1 = static_cast<int>(std::ceil((i + 1) / kEmaRate * options.frame_rate_hz));
            for (int f = std::max(f0, 0); f <= std::min(f1, frames - 1); ++f) bad[f] = true;
            x(i) = 0;
          }
        faces.col(info.marks.column(m, a)) = resample_track(x, kEmaRate, options.frame_rate_hz, frames);
      }
    for (int f = 0; f < frames; ++f)
      if (bad[f]) faces.row(f).setConstant(std::nan(""));
    UtteranceInfo ui;
    ui.id = id;
    ui.frames = frames;
    ui.speaker = id.substr(0, id.find('_'));
    if (auto t = io::read_file((fs::path(dir) / (id + ".txt")).string()); t.ok()) {
      ui.text = *t;
      while (!ui.text.empty() && (ui.text.back() == '\n' || ui.text.back() == '\r')) ui.text.pop_back();
    }
    std::vector<double> ends;
    auto phones = read_lab((fs::path(dir) / (id + (mocha ? ".lab" : "_phones.lab"))).string(), &ends);
    if (!phones.ok()) return phones.status();
    std::vector<std::pair<double, double>> silences;
    const auto is_silence = [](const std::string& l) { return l == "sp" || l == "sil" || l == "SIL"; };
    if (is_silence(phones->front().second)) silences.emplace_back(-1.0, ends.front() - options.silence_margin_s);
    if (phones->size() > 1 && is_silence(phones->back().second))
      silences.emplace_back(phones->back().first + options.silence_margin_s, 1e9);
    ui.neutral_frames = frames_inside(silences, frames, options.frame_rate_hz);
    if (ui.neutral_frames.empty()) ui.neutral_frames = {0, frames - 1};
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
