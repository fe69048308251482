#include "avhmm/corpus/import_session.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/io/csv_table.h"
#include "avhmm/common/json_fields.h"
#include "avhmm/training/face_mesh_marks.h"

namespace avhmm::corpus {

namespace fs = std::filesystem;
using Json = nlohmann::json;
namespace mj = avhmm::model_json;

namespace {


constexpr int kVersion = 1;
constexpr std::int64_t kVertexValues = 3 * kFaceMeshVertices;

std::uint32_t crc32(const std::string& bytes) {
  static std::uint32_t table[256];
  static bool ready = false;
  if (!ready) {
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table[n] = c;
    }
    ready = true;
  }
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::uint32_t le(const std::string& s, size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

// The session's files: a folder, or the entries of a stored zip (what session.js writes).
class SessionFiles {
 public:
  // A zip's bytes, `path` naming it in messages.
  static Result<SessionFiles> from_zip(const std::string& bytes, const std::string& path) {
    SessionFiles files;
    files.path_ = path;
    AVHMM_RETURN_IF_ERROR(files.read_zip(bytes));
    return files;
  }

  static Result<SessionFiles> open(const std::string& path) {
    std::error_code ec;
    SessionFiles files;
    files.path_ = path;
    if (fs::is_directory(path, ec)) return files;
    if (!fs::exists(path, ec)) return Status::Error(path + ": no such folder or file (expected the unpacked NAME-session.zip or the zip)");
    auto bytes = io::read_file(path);
    if (!bytes.ok()) return bytes.status();
    AVHMM_RETURN_IF_ERROR(files.read_zip(*bytes));
    return files;
  }

  // "DIR/NAME" or "ZIP:NAME", for messages.
  std::string where(const std::string& name) const { return entries_ ? path_ + ":" + name : (fs::path(path_) / name).string(); }

  Result<std::string> read(const std::string& name) const {
    if (!entries_) {
      std::error_code ec;
      const fs::path p = fs::path(path_) / name;
      if (!fs::is_regular_file(p, ec)) return Status::Error(where(name) + " is missing (a session folder holds " + kFiles + ")");
      return io::read_file(p.string());
    }
    const auto it = entries_->find(name);
    if (it == entries_->end()) return Status::Error(where(name) + " is missing (a session zip holds " + kFiles + ")");
    return it->second;
  }

  // The audio through libsndfile, which reads paths: a zip's entry goes to a temporary file.
  Result<io::Audio> read_audio(const std::string& name) const {
    if (!entries_) {
      std::error_code ec;
      if (!fs::is_regular_file(fs::path(path_) / name, ec)) return Status::Error(where(name) + " is missing");
      return io::read_audio((fs::path(path_) / name).string());
    }
    auto bytes = read(name);
    if (!bytes.ok()) return bytes.status();
    std::string temp = (fs::temp_directory_path() / "avhmm-session-XXXXXX.wav").string();
    const int fd = mkstemps(temp.data(), 4);
    if (fd < 0) return Status::Error("cannot create a temporary file for " + where(name));
    close(fd);
    Result<io::Audio> audio = Status::Error("");
    if (Status s = io::write_file_atomic(temp, *bytes); !s.ok()) audio = s;
    else audio = io::read_audio(temp);
    std::error_code ec;
    fs::remove(temp, ec);
    if (!audio.ok()) return Status::Error(where(name) + ": " + audio.message());
    return audio;
  }

 private:
  static constexpr const char* kFiles = "session.json, audio.wav, frames.csv and vertices.f32";

  Status read_zip(const std::string& z) {
    const std::string bad = path_ + ": not a session zip (";
    if (z.size() < 22) return Status::Error(bad + "too short)");
    size_t end = std::string::npos;
    for (size_t i = z.size() - 22 + 1; i-- > 0 && z.size() - i <= 22 + 65535;)
      if (le(z, i, 4) == 0x06054B50u) { end = i; break; }
    if (end == std::string::npos) return Status::Error(bad + "no end of central directory; unpack it with unzip and import the folder)");
    const std::uint32_t count = le(z, end + 10, 2), size = le(z, end + 12, 4), offset = le(z, end + 16, 4);
    if (static_cast<std::uint64_t>(offset) + size > end) return Status::Error(bad + "its central directory lies outside the file)");
    std::map<std::string, std::string> entries;
    size_t at = offset;
    for (std::uint32_t n = 0; n < count; ++n) {
      if (at + 46 > end || le(z, at, 4) != 0x02014B50u) return Status::Error(bad + "entry " + std::to_string(n) + " of the central directory is damaged)");
      const std::uint32_t method = le(z, at + 10, 2), crc = le(z, at + 16, 4), packed = le(z, at + 20, 4),
                          unpacked = le(z, at + 24, 4), name_length = le(z, at + 28, 2), extra = le(z, at + 30, 2),
                          comment = le(z, at + 32, 2), local = le(z, at + 42, 4);
      const std::string name = z.substr(at + 46, name_length);
      at += 46 + name_length + extra + comment;
      if (!name.empty() && name.back() == '/') continue;  // a folder entry
      if (method != 0 || packed != unpacked)
        return Status::Error(path_ + ": " + name + " is compressed (method " + std::to_string(method) +
                             "); the page saves stored zips: unpack this one with unzip and import the folder");
      // In 64 bits: a 32-bit offset near 2^32 plus the header's 30 bytes must not wrap around
      // to a small number that passes the check (found by tests/fuzz/session_zip_fuzz.cc).
      if (std::uint64_t{local} + 30 > z.size() || le(z, local, 4) != 0x04034B50u)
        return Status::Error(bad + name + ": damaged local header)");
      const std::uint64_t data = std::uint64_t{local} + 30 + le(z, local + 26, 2) + le(z, local + 28, 2);
      if (data + packed > z.size()) return Status::Error(path_ + ": " + name + " is cut short (the download did not finish?)");
      std::string bytes = z.substr(data, packed);
      if (crc32(bytes) != crc) return Status::Error(path_ + ": " + name + " fails its CRC-32 check (the file is damaged)");
      // Entries may sit in a folder (a zip re-made from the unpacked folder): keyed by the file name.
      entries[fs::path(name).filename().string()] = std::move(bytes);
    }
    entries_ = std::move(entries);
    return Status::Ok();
  }

  std::string path_;
  std::optional<std::map<std::string, std::string>> entries_;
};

Result<std::string> file_field(const Json& j, const std::string& p, const char* expected) {
  std::string file;
  AVHMM_ASSIGN(file, mj::read_string(j, p, "file"));
  if (file != expected)
    return Status::Error(mj::join_path(p, "file") + " is \"" + file + "\", expected \"" + expected + "\" (version " +
                         std::to_string(kVersion) + ")");
  return file;
}

// session.json's "options" (optional; each key too): TakeOptions' fields by their table's
// names, numbers as numbers and the integers within the table's bounds, then validate().
Status read_options(const Json& j, const std::string& p, TakeOptions* o) {
  if (!j.contains("options")) return Status::Ok();
  const Json& opts = j["options"];
  const std::string op = mj::join_path(p, "options");
  AVHMM_RETURN_IF_ERROR(mj::expect_object(opts, op));
  Status status = Status::Ok();
  TakeOptions::Fields(*o, [&](const FieldInfo& f, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (!status.ok() || !f.in_file() || !opts.contains(f.name)) return;
    if constexpr (std::is_same_v<T, int>) {
      Result<std::int64_t> v = mj::read_int(opts, op, f.name, static_cast<std::int64_t>(f.min),
                                            static_cast<std::int64_t>(f.max));
      if (v.ok()) value = static_cast<int>(*v);
      status = v.status();
    } else {
      static_assert(std::is_same_v<T, double>, "TakeOptions has numbers and integers");
      Result<double> v = mj::read_number(opts, op, f.name);
      if (v.ok()) value = *v;
      status = v.status();
    }
  });
  AVHMM_RETURN_IF_ERROR(status);
  if (Status s = validate(*o); !s.ok()) return Status::Error(op + ": " + s.message());
  return Status::Ok();
}

}  // namespace

namespace {

Result<Session> read_session_files(const SessionFiles& files) {
  std::string text;
  AVHMM_ASSIGN(text, files.read("session.json"));
  const std::string p = files.where("session.json");
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::Error(p + ": not valid JSON");
  if (!j.is_object()) return Status::Error(p + ": expected a JSON object");
  std::string format;
  AVHMM_ASSIGN(format, mj::read_string(j, p, "format"));
  if (format != "avhmm-session") return Status::Error(p + ": format is \"" + format + "\", expected \"avhmm-session\"");
  std::int64_t version = 0;
  AVHMM_ASSIGN(version, mj::read_int(j, p, "version", 1, 1000000));
  if (version != kVersion)
    return Status::Error(p + ": version " + std::to_string(version) + " is not supported: this avhmm reads version " +
                         std::to_string(kVersion) + (version > kVersion ? " (a newer page saved it: update avhmm)" : ""));
  Session session;
  if (j.contains("name")) AVHMM_ASSIGN(session.name, mj::read_string(j, p, "name"));
  if (j.contains("created")) AVHMM_ASSIGN(session.created, mj::read_string(j, p, "created"));
  AVHMM_RETURN_IF_ERROR(read_options(j, p, &session.options));
  Take& take = session.take;

  // The audio.
  const Json* audio_json = nullptr;
  AVHMM_ASSIGN(audio_json, mj::member(j, p, "audio"));
  const std::string ap = mj::join_path(p, "audio");
  AVHMM_RETURN_IF_ERROR(mj::expect_object(*audio_json, ap));
  std::string audio_file;
  AVHMM_ASSIGN(audio_file, file_field(*audio_json, ap, "audio.wav"));
  AVHMM_ASSIGN(take.sample_rate_hz, mj::read_number(*audio_json, ap, "sample_rate_hz"));
  if (!(take.sample_rate_hz >= 8000 && take.sample_rate_hz <= 384000 && take.sample_rate_hz == std::floor(take.sample_rate_hz)))
    return Status::Error(ap + ".sample_rate_hz " + std::to_string(take.sample_rate_hz) + " is not a whole rate in [8000, 384000] Hz");
  AVHMM_ASSIGN(take.audio_start_frame, mj::read_int(*audio_json, ap, "start_frame", std::numeric_limits<std::int64_t>::min() / 2,
                                                    std::numeric_limits<std::int64_t>::max() / 2));
  std::int64_t samples = 0;
  AVHMM_ASSIGN(samples, mj::read_int(*audio_json, ap, "samples", 0, std::numeric_limits<std::int32_t>::max()));
  if (samples > 0) {
    io::Audio audio;
    AVHMM_ASSIGN(audio, files.read_audio(audio_file));
    if (audio.sample_rate_hz != take.sample_rate_hz)
      return Status::Error(files.where(audio_file) + ": " + std::to_string(static_cast<long>(audio.sample_rate_hz)) + " Hz, but " +
                           ap + ".sample_rate_hz is " + std::to_string(static_cast<long>(take.sample_rate_hz)));
    if (static_cast<std::int64_t>(audio.samples.size()) != samples)
      return Status::Error(files.where(audio_file) + ": " + std::to_string(audio.samples.size()) + " samples, but " + ap +
                           ".samples is " + std::to_string(samples));
    take.samples = std::move(audio.samples);
  }

  // The frames: times and whether a face was found.
  const Json* frames_json = nullptr;
  AVHMM_ASSIGN(frames_json, mj::member(j, p, "frames"));
  const std::string fp = mj::join_path(p, "frames");
  AVHMM_RETURN_IF_ERROR(mj::expect_object(*frames_json, fp));
  std::string frames_file;
  AVHMM_ASSIGN(frames_file, file_field(*frames_json, fp, "frames.csv"));
  std::int64_t frames = 0;
  AVHMM_ASSIGN(frames, mj::read_int(*frames_json, fp, "count", 0, 100000000));
  std::string csv_text;
  AVHMM_ASSIGN(csv_text, files.read(frames_file));
  io::CsvTable csv;
  AVHMM_ASSIGN(csv, io::parse_csv(csv_text, files.where(frames_file)));
  const std::string cp = files.where(frames_file);
  if (csv.header != std::vector<std::string>{"frame", "time_s", "face"})
    return Status::Error(cp + ": header must be frame,time_s,face");
  if (csv.values.rows() != frames)
    return Status::Error(cp + ": " + std::to_string(csv.values.rows()) + " frames, but " + fp + ".count is " + std::to_string(frames));
  std::vector<bool> face(static_cast<size_t>(frames));
  for (Eigen::Index f = 0; f < frames; ++f) {
    if (csv.values(f, 0) != static_cast<double>(f))
      return Status::Error(cp + ": row " + std::to_string(f) + " has frame " + std::to_string(csv.values(f, 0)) + ", expected " + std::to_string(f));
    const double flag = csv.values(f, 2);
    if (flag != 0 && flag != 1) return Status::Error(cp + ": frame " + std::to_string(f) + " has face " + std::to_string(flag) + ", expected 0 or 1");
    face[f] = flag == 1;
    take.frame_times_s.push_back(csv.values(f, 1));
  }

  // The vertices [frames, 468, 3], float32 little-endian.
  const Json* vertices_json = nullptr;
  AVHMM_ASSIGN(vertices_json, mj::member(j, p, "vertices"));
  const std::string vp = mj::join_path(p, "vertices");
  AVHMM_RETURN_IF_ERROR(mj::expect_object(*vertices_json, vp));
  std::string vertices_file, encoding;
  AVHMM_ASSIGN(vertices_file, file_field(*vertices_json, vp, "vertices.f32"));
  AVHMM_ASSIGN(encoding, mj::read_string(*vertices_json, vp, "encoding"));
  if (encoding != "float32le") return Status::Error(vp + ".encoding is \"" + encoding + "\", expected \"float32le\"");
  std::string bytes;
  AVHMM_ASSIGN(bytes, files.read(vertices_file));
  const std::int64_t expected = frames * kVertexValues * 4;
  if (static_cast<std::int64_t>(bytes.size()) != expected)
    return Status::Error(files.where(vertices_file) + ": " + std::to_string(bytes.size()) + " bytes, expected " + std::to_string(frames) +
                         " frames · 468 · 3 · 4 = " + std::to_string(expected));
  static_assert(std::numeric_limits<float>::is_iec559, "vertices.f32 holds IEEE floats");
  std::vector<float> vertices(static_cast<size_t>(frames * kVertexValues));
  for (size_t i = 0; i < vertices.size(); ++i) {
    const std::uint32_t u = le(bytes, 4 * i, 4);
    std::memcpy(&vertices[i], &u, 4);
  }
  for (std::int64_t f = 0; f < frames; ++f)
    if (!face[f]) std::fill_n(vertices.begin() + f * kVertexValues, kVertexValues, std::numeric_limits<float>::quiet_NaN());
  auto marks = face_mesh_to_marks(vertices.data(), static_cast<Eigen::Index>(frames));
  if (!marks.ok()) return Status::Error(files.where(vertices_file) + ": " + marks.message());
  take.marks = std::move(marks).value();
  for (std::int64_t f = 0; f < frames; ++f)
    if (face[f] && !take.marks.row(f).allFinite())
      return Status::Error(files.where(vertices_file) + ": frame " + std::to_string(f) + " has a face (frames.csv) but NaN vertices");

  // The sentences.
  const Json* sentences = nullptr;
  AVHMM_ASSIGN(sentences, mj::member(j, p, "sentences"));
  const std::string sp = mj::join_path(p, "sentences");
  if (!sentences->is_array()) return Status::Error(sp + " must be an array of {id, text, start_s, end_s}");
  for (size_t i = 0; i < sentences->size(); ++i) {
    const Json& s = (*sentences)[i];
    const std::string at = sp + "[" + std::to_string(i) + "]";
    AVHMM_RETURN_IF_ERROR(mj::expect_object(s, at));
    TakeSentence sentence;
    AVHMM_ASSIGN(sentence.id, mj::read_string(s, at, "id"));
    if (s.contains("text")) AVHMM_ASSIGN(sentence.text, mj::read_string(s, at, "text"));
    AVHMM_ASSIGN(sentence.start_s, mj::read_number(s, at, "start_s"));
    AVHMM_ASSIGN(sentence.end_s, mj::read_number(s, at, "end_s"));
    // Optional (both or neither): the presses on the page's wall clock, for the drift check.
    if (s.contains("wall_start_s") || s.contains("wall_end_s")) {
      AVHMM_ASSIGN(sentence.wall_start_s, mj::read_number(s, at, "wall_start_s"));
      AVHMM_ASSIGN(sentence.wall_end_s, mj::read_number(s, at, "wall_end_s"));
    }
    take.sentences.push_back(std::move(sentence));
  }
  return session;
}

}  // namespace

Result<Session> read_session(const std::string& path) {
  SessionFiles files;
  AVHMM_ASSIGN(files, SessionFiles::open(path));
  return read_session_files(files);
}

Result<Session> read_session_zip(const std::string& bytes, const std::string& name) {
  SessionFiles files;
  AVHMM_ASSIGN(files, SessionFiles::from_zip(bytes, name));
  return read_session_files(files);
}

Status import_session(const std::string& path, const std::string& out, bool overwrite,
                      const SessionImportOptions& options, ImportReport* report) {
  Session session;
  AVHMM_ASSIGN(session, read_session(path));
  auto built = take_to_corpus(session.take, session.options);
  if (!built.ok()) return Status::Error(path + ": " + built.message());
  TakeCorpus& take = *built;
  const int kept = static_cast<int>(take.corpus.utterances.size());
  std::string left;
  for (const std::string& id : take.left) left += (left.empty() ? "" : ", ") + id;
  if (kept == 0)
    return Status::Error(path + ": no sentence of the take (" + std::to_string(session.take.sentences.size()) +
                         ") has a face in at least " + std::to_string(static_cast<int>(std::lround(100 * session.options.min_face_fraction))) +
                         "% of its frames: no face was found in the recording (the page says so too)");
  if (!options.all && kept < 2)
    return Status::Error(path + ": only " + std::to_string(kept) +
                         " sentence has a face: nothing is left to train on after the held-out split (--all keeps it)");
  const int held = options.all ? 0 : take.held_out;

  auto writer = CorpusWriter::create(out, overwrite);
  if (!writer.ok()) return writer.status();
  std::optional<CorpusWriter> held_writer;
  if (!options.held_out_dir.empty() && held > 0) {
    auto w = CorpusWriter::create(options.held_out_dir, overwrite);
    if (!w.ok()) return w.status();
    held_writer.emplace(std::move(*w));
  }
  const std::string name = options.name.empty() ? (session.name.empty() ? fs::path(out).filename().string() : session.name) : options.name;
  auto corpus_info = [&](const std::string& corpus_name) {
    CorpusInfo info;
    info.name = corpus_name;
    set_ibug68_layout(&info, nullptr);
    info.frame_rate_hz = session.options.frame_rate_hz;
    info.neutral.method = NeutralMethod::kUtteranceFrames;
    info.source = "a take of the page's Train on my voice panel (" + (session.name.empty() ? std::string("session") : session.name) +
                  (session.created.empty() ? "" : ", " + session.created) +
                  "), tracked by the MediaPipe face mesh; `avhmm corpus import session`";
    return info;
  };
  CorpusInfo train_info = corpus_info(name), held_info = corpus_info(name + "-held-out");
  std::vector<io::Audio> train_audio, held_audio;
  std::vector<Eigen::MatrixXd> train_faces, held_faces;
  ImportReport local;
  for (int i = 0; i < kept; ++i) {
    TrainingUtterance& u = take.corpus.utterances[i];
    const bool is_held = i >= kept - held;
    UtteranceInfo ui;
    ui.id = u.id;
    ui.text = take.texts[i];
    ui.speaker = session.name;
    ui.frames = static_cast<int>(u.faces.rows());
    ui.neutral_frames = u.neutral_frames;
    const std::vector<int> missing = missing_frames(u.faces);
    if (!is_held || held_writer) {
      local.utterances++;
      local.frames += ui.frames;
      local.missing += static_cast<long>(missing.size());
    }
    io::Audio audio{std::move(u.samples), u.sample_rate_hz};
    if (is_held) {
      held_info.utterances.push_back(ui);
      held_audio.push_back(std::move(audio));
      held_faces.push_back(std::move(u.faces));
    } else {
      train_info.utterances.push_back(ui);
      train_audio.push_back(std::move(audio));
      train_faces.push_back(std::move(u.faces));
    }
  }
  if (!left.empty()) local.notes.push_back("left out (a face in too few frames, or under 2 frames long): " + left);
  if (held > 0) {
    std::string ids;
    for (const auto& u : held_info.utterances) ids += (ids.empty() ? "" : ", ") + u.id;
    local.notes.push_back("held out (the page scores on them" +
                          (held_writer ? ", written to " + options.held_out_dir : std::string(", not written: --held-out DIR")) + "): " + ids);
  }
  if (take.clock_corrected) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "clock drift: the take's audio clock ran %.2f %% %s than the camera's; the audio was put on the camera's "
                  "clock (%d linear piece%s, moved by up to %.3f s)",
                  100 * std::abs(take.clock_drift), take.clock_drift < 0 ? "slower" : "faster", take.clock_pieces,
                  take.clock_pieces == 1 ? "" : "s", take.clock_shift_s);
    local.notes.push_back(line);
  }
  if (!take.in_sync) {
    char drift[32];
    std::snprintf(drift, sizeof drift, "%.1f %%", 100 * std::abs(take.clock_drift));
    local.notes.push_back(std::string("warning: the take's audio clock ran ") + drift + (take.clock_drift < 0 ? " slower" : " faster") +
                          " than the page's wall clock, more than the " +
                          std::to_string(static_cast<int>(std::lround(100 * session.options.max_clock_drift))) +
                          " % the page corrects (it refuses to train on this take: a machine that starved, dropouts rather "
                          "than a rate): sound and lips may not line up; check with `avhmm eval --opening --scan-offsets`");
  }
  if (!take.enough)
    local.notes.push_back("warning: " + std::to_string(static_cast<int>(std::lround(take.seconds))) + " s in " + std::to_string(kept) +
                          " sentences with a face; the page trains on at least " +
                          std::to_string(static_cast<int>(session.options.min_seconds)) + " s in " +
                          std::to_string(session.options.min_utterances) + " sentences");
  AVHMM_RETURN_IF_ERROR(writer->add_all_and_finish(train_info, train_audio, train_faces));
  if (held_writer) AVHMM_RETURN_IF_ERROR(held_writer->add_all_and_finish(held_info, held_audio, held_faces));
  if (report) *report = std::move(local);
  return Status::Ok();
}

}  // namespace avhmm::corpus
