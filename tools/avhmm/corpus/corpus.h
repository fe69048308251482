// The project's corpus layout (specified in docs/corpus.md): a folder with corpus.json and,
// per utterance, ID.wav plus ID.marks.csv (one row per video frame, header
// frame,<mark>_x…,<mark>_y…[,<mark>_z…] in corpus.json's mark order; NaN = missing frame).
// Reading checks everything a consumer relies on (mark header, frame numbering, audio and
// marks aligned within one frame) and names the file and the problem when it fails.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/training/training_corpus.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm::corpus {

// How the neutral face f_0 of an utterance is chosen (docs/corpus.md, "neutral"): the
// core's type, which the in-memory training corpus shares.
using avhmm::NeutralMethod;
using avhmm::NeutralSpec;

struct UtteranceInfo {
  std::string id;       // file stem: ID.wav, ID.marks.csv
  std::string text;     // what is said (informative)
  std::string speaker;  // informative
  int frames = 0;       // rows of ID.marks.csv (0 for audio-only corpora)
  std::vector<int> neutral_frames;  // for NeutralMethod::kUtteranceFrames
};

struct CorpusInfo {
  std::string name;
  double frame_rate_hz = 30;
  bool audio_only = false;   // no marks files at all (the multi-speaker speech corpus)
  MarkLayout marks;          // empty for audio-only corpora
  std::string units;         // of the mark coordinates, e.g. "px", "mm"
  std::vector<std::string> reference_marks;  // marks that do not move with speech
  HeadMotion head_motion = HeadMotion::kNone;
  NeutralSpec neutral;
  std::string source;   // where the data come from
  std::string licence;  // its licence text
  std::map<std::string, std::string> feature_points;  // mark name → MPEG-4 FP ("8.3")
  std::vector<UtteranceInfo> utterances;

  int find_utterance(const std::string& id) const;
};

struct Utterance {
  const UtteranceInfo* info = nullptr;
  io::Audio audio;
  Eigen::MatrixXd faces;  // [T, P·dim], coordinate-major as MarkLayout; NaN rows = missing
};

// corpus.json ↔ CorpusInfo. parse_corpus_json validates everything that needs no data
// files (names, dimension, reference marks among the marks, neutral spec in range).
Result<CorpusInfo> parse_corpus_json(const std::string& text, const std::string& name);
std::string format_corpus_json(const CorpusInfo& info);

// Reads DIR/corpus.json ("DIR is not a corpus folder: DIR/corpus.json is missing" when absent).
Result<CorpusInfo> read_corpus_info(const std::string& dir);
Status write_corpus_info(const std::string& dir, const CorpusInfo& info);

// ID.marks.csv ↔ faces [T, P·dim]. The header must be exactly marks_header(layout); the
// frame column must count 0, 1, 2, …
std::vector<std::string> marks_header(const MarkLayout& layout);
Result<Eigen::MatrixXd> read_marks(const std::string& path, const MarkLayout& layout);
Status write_marks(const std::string& path, const MarkLayout& layout, const Eigen::Ref<const Eigen::MatrixXd>& faces);

// Reads utterance `index`: audio always, marks unless audio-only; checks the audio lasts
// as long as the marks to within one frame and that the frame count matches corpus.json.
Result<Utterance> read_utterance(const std::string& dir, const CorpusInfo& info, int index);

// Frames whose row has a NaN, e.g. for `corpus info` and import reports.
std::vector<int> missing_frames(const Eigen::Ref<const Eigen::MatrixXd>& faces);

// The neutral frames of utterance `index` (of `frames` rows) under info.neutral; kFrame
// returns the explicit frame only for its own utterance (empty otherwise).
Result<std::vector<int>> neutral_frames_of(const CorpusInfo& info, int index, int frames);

// Path helpers.
std::string wav_path(const std::string& dir, const std::string& id);
std::string marks_path(const std::string& dir, const std::string& id);

// Writes a whole corpus atomically as a folder: everything goes to OUT.partial-PID first,
// which replaces OUT only when complete, so a failed import leaves OUT as it was.
class CorpusWriter {
 public:
  // Fails when OUT exists and `overwrite` is false, or the staging folder cannot be made.
  static Result<CorpusWriter> create(const std::string& out, bool overwrite);
  const std::string& staging_dir() const { return staging_; }
  Status add(const UtteranceInfo& info, const io::Audio& audio, const MarkLayout& layout,
             const Eigen::Ref<const Eigen::MatrixXd>& faces, bool audio_only);
  // Writes corpus.json and moves the folder into place.
  Status finish(const CorpusInfo& info);
  // For importers that hold every utterance in memory: validates `info` as a whole (as
  // parse_corpus_json reads it back: neutral frame in range, reference marks, …) before
  // anything is written, then adds utterance i with audio[i] and faces[i] and finishes.
  Status add_all_and_finish(const CorpusInfo& info, const std::vector<io::Audio>& audio,
                            const std::vector<Eigen::MatrixXd>& faces);
  // Removes the staging folder if finish() was not reached.
  ~CorpusWriter();
  CorpusWriter(CorpusWriter&& other) noexcept;
  CorpusWriter& operator=(CorpusWriter&&) = delete;
  CorpusWriter(const CorpusWriter&) = delete;

 private:
  CorpusWriter(std::string out, std::string staging, bool overwrite)
      : out_(std::move(out)), staging_(std::move(staging)), overwrite_(overwrite) {}
  std::string out_, staging_;
  bool overwrite_ = false;
  bool done_ = false;
};

Result<HeadMotion> parse_head_motion(const std::string& name);

}  // namespace avhmm::corpus
