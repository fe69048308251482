#include "avhmm/corpus/corpus.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <system_error>

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/common/json_fields.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;
using Json = nlohmann::json;
namespace mj = avhmm::model_json;

int CorpusInfo::find_utterance(const std::string& id) const {
  for (size_t i = 0; i < utterances.size(); ++i)
    if (utterances[i].id == id) return static_cast<int>(i);
  return -1;
}

Result<HeadMotion> parse_head_motion(const std::string& name) {
  if (name == "none") return HeadMotion::kNone;
  if (name == "translation") return HeadMotion::kTranslation;
  if (name == "rigid") return HeadMotion::kRigid;
  if (name == "similarity") return HeadMotion::kSimilarity;
  return Status::Error("head motion \"" + name + "\", expected none, translation, rigid or similarity");
}

namespace {

const char* neutral_method_name(NeutralMethod m) {
  switch (m) {
    case NeutralMethod::kFrame: return "frame";
    case NeutralMethod::kUtteranceFrames: return "utterance_frames";
    case NeutralMethod::kFirstLast: return "first_last";
  }
  return "first_last";
}

Result<std::string> optional_string(const Json& object, const std::string& parent, const char* key) {
  if (!object.contains(key)) return std::string();
  return mj::read_string(object, parent, key);
}

Result<std::vector<int>> read_int_array(const Json& object, const std::string& parent, const char* key) {
  std::vector<int> out;
  if (!object.contains(key)) return out;
  const Json& a = object[key];
  if (!a.is_array()) return Status::Error(mj::join_path(parent, key) + " is not an array of frame indices");
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number_integer() || a[i].get<std::int64_t>() < 0 || a[i].get<std::int64_t>() > 100000000)
      return Status::Error(mj::join_path(parent, key) + "[" + std::to_string(i) + "] is not a frame index ≥ 0");
    out.push_back(static_cast<int>(a[i].get<std::int64_t>()));
  }
  return out;
}


}  // namespace

Result<CorpusInfo> parse_corpus_json(const std::string& text, const std::string& name) {
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::Error(name + ": not valid JSON");
  if (!j.is_object()) return Status::Error(name + ": expected a JSON object");
  const std::string p = name;
  CorpusInfo info;
  std::string format;
  AVHMM_ASSIGN(format, mj::read_string(j, p, "format"));
  if (format != "avhmm-corpus") return Status::Error(name + ": format is \"" + format + "\", expected \"avhmm-corpus\"");
  std::int64_t version = 0;
  AVHMM_ASSIGN(version, mj::read_int(j, p, "version", 1, 1000));
  if (version != 1) return Status::Error(name + ": version " + std::to_string(version) + " is not supported (expected 1)");
  AVHMM_ASSIGN(info.name, optional_string(j, p, "name"));
  AVHMM_ASSIGN(info.frame_rate_hz, mj::read_number(j, p, "frame_rate_hz"));
  if (!(info.frame_rate_hz > 0 && info.frame_rate_hz <= 1000))
    return Status::Error(name + ": frame_rate_hz " + std::to_string(info.frame_rate_hz) + " is not in (0, 1000]");
  AVHMM_ASSIGN(info.audio_only, mj::read_bool(j, p, "audio_only"));
  AVHMM_ASSIGN(info.source, optional_string(j, p, "source"));
  AVHMM_ASSIGN(info.licence, optional_string(j, p, "licence"));
  if (!info.audio_only) {
    const Json* marks = nullptr;
    AVHMM_ASSIGN(marks, mj::member(j, p, "marks"));
    const std::string mp = mj::join_path(p, "marks");
    AVHMM_RETURN_IF_ERROR(mj::expect_object(*marks, mp));
    AVHMM_ASSIGN(info.marks.names, mj::read_string_array(*marks, mp, "names"));
    std::int64_t dim = 0;
    AVHMM_ASSIGN(dim, mj::read_int(*marks, mp, "dim", 2, 3));
    info.marks.dim = static_cast<int>(dim);
    if (info.marks.names.empty()) return Status::Error(mp + ".names is empty");
    for (size_t i = 0; i < info.marks.names.size(); ++i) {
      const std::string& n = info.marks.names[i];
      if (n.empty() || n.find_first_of(", \t\"") != std::string::npos)
        return Status::Error(mp + ".names[" + std::to_string(i) + "] \"" + n + "\" is not a plain name");
      if (info.marks.find(n) != static_cast<int>(i)) return Status::Error(mp + ".names has \"" + n + "\" twice");
    }
    AVHMM_ASSIGN(info.units, optional_string(*marks, mp, "units"));
    if (marks->contains("feature_points")) {
      const Json& fp = (*marks)["feature_points"];
      if (!fp.is_object()) return Status::Error(mp + ".feature_points is not an object (mark name → FP)");
      for (auto it = fp.begin(); it != fp.end(); ++it) {
        if (!it.value().is_string()) return Status::Error(mp + ".feature_points." + it.key() + " is not a string");
        if (info.marks.find(it.key()) < 0)
          return Status::Error(mp + ".feature_points names \"" + it.key() + "\", which is not one of the marks");
        info.feature_points[it.key()] = it.value().get<std::string>();
      }
    }
    if (j.contains("reference_marks")) AVHMM_ASSIGN(info.reference_marks, mj::read_string_array(j, p, "reference_marks"));
    for (const std::string& r : info.reference_marks)
      if (info.marks.find(r) < 0) return Status::Error(name + ": reference mark \"" + r + "\" is not one of the marks");
    std::string motion = info.reference_marks.empty() ? "none" : "similarity";
    if (j.contains("head_motion")) AVHMM_ASSIGN(motion, mj::read_string(j, p, "head_motion"));
    auto m = parse_head_motion(motion);
    if (!m.ok()) return Status::Error(name + ": " + m.message());
    info.head_motion = *m;
    const size_t needed = info.head_motion == HeadMotion::kNone ? 0
                          : info.head_motion == HeadMotion::kTranslation ? 1
                          : static_cast<size_t>(info.marks.dim);
    if (info.reference_marks.size() < needed)
      return Status::Error(name + ": head_motion \"" + motion + "\" needs at least " + std::to_string(needed) +
                           " reference_marks, found " + std::to_string(info.reference_marks.size()));
    const Json* neutral = nullptr;
    AVHMM_ASSIGN(neutral, mj::member(j, p, "neutral"));
    const std::string np = mj::join_path(p, "neutral");
    AVHMM_RETURN_IF_ERROR(mj::expect_object(*neutral, np));
    std::string method;
    AVHMM_ASSIGN(method, mj::read_string(*neutral, np, "method"));
    if (method == "frame") {
      info.neutral.method = NeutralMethod::kFrame;
      AVHMM_ASSIGN(info.neutral.utterance, mj::read_string(*neutral, np, "utterance"));
      std::int64_t f = 0;
      AVHMM_ASSIGN(f, mj::read_int(*neutral, np, "frame", 0, 100000000));
      info.neutral.frame = static_cast<int>(f);
    } else if (method == "utterance_frames") {
      info.neutral.method = NeutralMethod::kUtteranceFrames;
    } else if (method == "first_last") {
      info.neutral.method = NeutralMethod::kFirstLast;
      std::int64_t c = 3;
      if (neutral->contains("count")) AVHMM_ASSIGN(c, mj::read_int(*neutral, np, "count", 1, 100000));
      info.neutral.count = static_cast<int>(c);
    } else {
      return Status::Error(np + ".method is \"" + method + "\", expected frame, utterance_frames or first_last");
    }
  }
  const Json* utterances = nullptr;
  AVHMM_ASSIGN(utterances, mj::member(j, p, "utterances"));
  if (!utterances->is_array()) return Status::Error(name + ": utterances is not an array");
  for (size_t i = 0; i < utterances->size(); ++i) {
    const Json& u = (*utterances)[i];
    const std::string up = mj::join_path(p, "utterances[" + std::to_string(i) + "]");
    AVHMM_RETURN_IF_ERROR(mj::expect_object(u, up));
    UtteranceInfo ui;
    AVHMM_ASSIGN(ui.id, mj::read_string(u, up, "id"));
    if (ui.id.empty() || ui.id.find_first_of("/\\") != std::string::npos || ui.id[0] == '.')
      return Status::Error(up + ".id \"" + ui.id + "\" is not a plain file stem");
    AVHMM_ASSIGN(ui.text, optional_string(u, up, "text"));
    AVHMM_ASSIGN(ui.speaker, optional_string(u, up, "speaker"));
    if (!info.audio_only) {
      std::int64_t frames = 0;
      AVHMM_ASSIGN(frames, mj::read_int(u, up, "frames", 1, 100000000));
      ui.frames = static_cast<int>(frames);
      AVHMM_ASSIGN(ui.neutral_frames, read_int_array(u, up, "neutral_frames"));
      for (int f : ui.neutral_frames)
        if (f >= ui.frames)
          return Status::Error(up + ".neutral_frames has frame " + std::to_string(f) + ", but the utterance has " +
                               std::to_string(ui.frames) + " frames (0.." + std::to_string(ui.frames - 1) + ")");
      if (info.neutral.method == NeutralMethod::kUtteranceFrames && ui.neutral_frames.empty())
        return Status::Error(up + ".neutral_frames is missing or empty, but neutral.method is utterance_frames");
    }
    if (info.find_utterance(ui.id) >= 0) return Status::Error(up + ".id \"" + ui.id + "\" appears twice");
    info.utterances.push_back(std::move(ui));
  }
  if (!info.audio_only && info.neutral.method == NeutralMethod::kFrame) {
    const int u = info.find_utterance(info.neutral.utterance);
    if (u < 0) return Status::Error(name + ": neutral.utterance \"" + info.neutral.utterance + "\" is not an utterance");
    if (info.neutral.frame >= info.utterances[u].frames)
      return Status::Error(name + ": neutral.frame " + std::to_string(info.neutral.frame) + " is out of range: " +
                           info.neutral.utterance + " has " + std::to_string(info.utterances[u].frames) +
                           " frames (0.." + std::to_string(info.utterances[u].frames - 1) + ")");
  }
  return info;
}

std::string format_corpus_json(const CorpusInfo& info) {
  Json j = Json::object();
  j["format"] = "avhmm-corpus";
  j["version"] = 1;
  j["name"] = info.name;
  j["frame_rate_hz"] = info.frame_rate_hz;
  j["audio_only"] = info.audio_only;
  j["source"] = info.source;
  j["licence"] = info.licence;
  if (!info.audio_only) {
    Json marks = Json::object();
    marks["names"] = info.marks.names;
    marks["dim"] = info.marks.dim;
    marks["units"] = info.units;
    Json fp = Json::object();
    for (const auto& [mark, point] : info.feature_points) fp[mark] = point;
    marks["feature_points"] = fp;
    j["marks"] = marks;
    j["reference_marks"] = info.reference_marks;
    j["head_motion"] = head_motion_name(info.head_motion);
    Json neutral = Json::object();
    neutral["method"] = neutral_method_name(info.neutral.method);
    if (info.neutral.method == NeutralMethod::kFrame) {
      neutral["utterance"] = info.neutral.utterance;
      neutral["frame"] = info.neutral.frame;
    } else if (info.neutral.method == NeutralMethod::kFirstLast) {
      neutral["count"] = info.neutral.count;
    }
    j["neutral"] = neutral;
  }
  Json list = Json::array();
  for (const UtteranceInfo& u : info.utterances) {
    Json e = Json::object();
    e["id"] = u.id;
    if (!u.text.empty()) e["text"] = u.text;
    if (!u.speaker.empty()) e["speaker"] = u.speaker;
    if (!info.audio_only) {
      e["frames"] = u.frames;
      if (!u.neutral_frames.empty()) e["neutral_frames"] = u.neutral_frames;
    }
    list.push_back(e);
  }
  j["utterances"] = list;
  return j.dump(1) + "\n";
}

Result<CorpusInfo> read_corpus_info(const std::string& dir) {
  const std::string path = (fs::path(dir) / "corpus.json").string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + " is not a folder");
  if (!fs::exists(path, ec)) return Status::Error(dir + " is not a corpus folder: " + path + " is missing");
  auto text = io::read_file(path);
  if (!text.ok()) return text.status();
  return parse_corpus_json(*text, path);
}

Status write_corpus_info(const std::string& dir, const CorpusInfo& info) {
  return io::write_file_atomic((fs::path(dir) / "corpus.json").string(), format_corpus_json(info));
}

std::string wav_path(const std::string& dir, const std::string& id) { return (fs::path(dir) / (id + ".wav")).string(); }
std::string marks_path(const std::string& dir, const std::string& id) {
  return (fs::path(dir) / (id + ".marks.csv")).string();
}

std::vector<std::string> marks_header(const MarkLayout& layout) {
  static const char* const kAxis[] = {"_x", "_y", "_z"};
  std::vector<std::string> header{"frame"};
  for (int a = 0; a < layout.dim; ++a)
    for (const std::string& n : layout.names) header.push_back(n + kAxis[a]);
  return header;
}

Result<Eigen::MatrixXd> read_marks(const std::string& path, const MarkLayout& layout) {
  auto table = io::read_csv(path);
  if (!table.ok()) return table.status();
  const std::vector<std::string> expected = marks_header(layout);
  if (table->header.size() != expected.size()) {
    return Status::Error(path + ": " + std::to_string(table->header.size()) + " columns, expected " +
                         std::to_string(expected.size()) + " (frame + " + std::to_string(layout.num_marks()) +
                         " marks x " + std::to_string(layout.dim) + " as in corpus.json)");
  }
  for (size_t c = 0; c < expected.size(); ++c)
    if (table->header[c] != expected[c])
      return Status::Error(path + ": column " + std::to_string(c + 1) + " is \"" + table->header[c] + "\", expected \"" +
                           expected[c] + "\" (corpus.json's mark order, all x, then all y" +
                           (layout.dim == 3 ? ", then all z)" : ")"));
  const Eigen::MatrixXd& v = table->values;
  if (v.rows() == 0) return Status::Error(path + ": no frames");
  for (Eigen::Index r = 0; r < v.rows(); ++r)
    if (!(v(r, 0) == static_cast<double>(r)))
      return Status::Error(path + ": row " + std::to_string(r + 2) + " has frame " + std::to_string(v(r, 0)) +
                           ", expected " + std::to_string(r) + " (one row per frame, counting from 0)");
  return Eigen::MatrixXd(v.rightCols(v.cols() - 1));
}

Status write_marks(const std::string& path, const MarkLayout& layout, const Eigen::Ref<const Eigen::MatrixXd>& faces) {
  if (faces.cols() != layout.face_size())
    return Status::Error("write_marks " + path + ": " + std::to_string(faces.cols()) + " columns, expected " +
                         std::to_string(layout.face_size()));
  io::CsvTable table;
  table.header = marks_header(layout);
  table.values.resize(faces.rows(), faces.cols() + 1);
  for (Eigen::Index r = 0; r < faces.rows(); ++r) table.values(r, 0) = static_cast<double>(r);
  table.values.rightCols(faces.cols()) = faces;
  // A partly missing frame is a missing frame: write the whole row as NaN, never a mix.
  for (Eigen::Index r = 0; r < faces.rows(); ++r)
    if (!faces.row(r).allFinite()) table.values.row(r).tail(faces.cols()).setConstant(std::nan(""));
  return io::write_csv(path, table);
}

std::vector<int> missing_frames(const Eigen::Ref<const Eigen::MatrixXd>& faces) {
  std::vector<int> out;
  for (Eigen::Index r = 0; r < faces.rows(); ++r)
    if (!faces.row(r).allFinite()) out.push_back(static_cast<int>(r));
  return out;
}

Result<Utterance> read_utterance(const std::string& dir, const CorpusInfo& info, int index) {
  assert(index >= 0 && index < static_cast<int>(info.utterances.size()));
  Utterance u;
  u.info = &info.utterances[index];
  auto audio = io::read_audio(wav_path(dir, u.info->id));
  if (!audio.ok()) return audio.status();
  u.audio = std::move(*audio);
  if (info.audio_only) return u;
  const std::string path = marks_path(dir, u.info->id);
  auto faces = read_marks(path, info.marks);
  if (!faces.ok()) return faces.status();
  u.faces = std::move(*faces);
  if (u.faces.rows() != u.info->frames)
    return Status::Error(path + ": " + std::to_string(u.faces.rows()) + " frames, corpus.json says " +
                         std::to_string(u.info->frames));
  const double audio_s = static_cast<double>(u.audio.samples.size()) / u.audio.sample_rate_hz;
  const double marks_s = static_cast<double>(u.faces.rows()) / info.frame_rate_hz;
  if (std::abs(audio_s - marks_s) > 1.0 / info.frame_rate_hz + 1e-9) {
    return Status::Error(wav_path(dir, u.info->id) + " lasts " + std::to_string(audio_s) + " s but its marks " +
                         std::to_string(u.faces.rows()) + " frames at " + std::to_string(info.frame_rate_hz) +
                         " fps = " + std::to_string(marks_s) + " s: audio and marks must agree within one frame");
  }
  return u;
}

Result<std::vector<int>> neutral_frames_of(const CorpusInfo& info, int index, int frames) {
  const UtteranceInfo& u = info.utterances[index];
  return avhmm::neutral_frames_of(info.neutral, u.id, u.neutral_frames, frames);
}

Result<CorpusWriter> CorpusWriter::create(const std::string& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec) && !overwrite)
    return Status::Error(out + " exists; pass --force to replace it (nothing was written)");
  const std::string staging = out + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec) || ec)
    return Status::Error("cannot create " + staging + ": " + ec.message());
  return CorpusWriter(out, staging, overwrite);
}

CorpusWriter::CorpusWriter(CorpusWriter&& other) noexcept
    : out_(std::move(other.out_)), staging_(std::move(other.staging_)), overwrite_(other.overwrite_), done_(other.done_) {
  other.done_ = true;
}

CorpusWriter::~CorpusWriter() {
  if (done_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

Status CorpusWriter::add(const UtteranceInfo& info, const io::Audio& audio, const MarkLayout& layout,
                         const Eigen::Ref<const Eigen::MatrixXd>& faces, bool audio_only) {
  AVHMM_RETURN_IF_ERROR(io::write_wav(wav_path(staging_, info.id), audio));
  if (!audio_only) AVHMM_RETURN_IF_ERROR(write_marks(marks_path(staging_, info.id), layout, faces));
  return Status::Ok();
}

Status CorpusWriter::add_all_and_finish(const CorpusInfo& info, const std::vector<io::Audio>& audio,
                                        const std::vector<Eigen::MatrixXd>& faces) {
  auto check = parse_corpus_json(format_corpus_json(info), out_ + "/corpus.json");
  if (!check.ok()) return check.status();
  for (size_t i = 0; i < info.utterances.size(); ++i)
    AVHMM_RETURN_IF_ERROR(add(info.utterances[i], audio[i], info.marks, faces[i], false));
  return finish(info);
}

Status CorpusWriter::finish(const CorpusInfo& info) {
  // Validate what we are about to publish by reading it back like any consumer would.
  const std::string text = format_corpus_json(info);
  auto check = parse_corpus_json(text, out_ + "/corpus.json");
  if (!check.ok()) return check.status();
  AVHMM_RETURN_IF_ERROR(io::write_file_atomic((fs::path(staging_) / "corpus.json").string(), text));
  std::error_code ec;
  std::string old;
  if (fs::exists(out_, ec)) {
    if (!overwrite_) return Status::Error(out_ + " appeared while writing; nothing replaced");
    old = out_ + ".old-" + std::to_string(::getpid());
    fs::rename(out_, old, ec);
    if (ec) return Status::Error("cannot move the old " + out_ + " aside: " + ec.message());
  }
  fs::rename(staging_, out_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, out_, ec);
    return Status::Error("cannot move " + staging_ + " to " + out_);
  }
  done_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
  return Status::Ok();
}

}  // namespace avhmm::corpus
