// Importers from the real data sets (and a generic CSV layout) into the corpus layout of
// docs/corpus.md. Each reads everything and validates it before writing anything: the
// output folder appears complete, or not at all (CorpusWriter).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"

namespace avhmm::corpus {

// What an import found, for the CLI to print.
struct ImportReport {
  int utterances = 0;
  long frames = 0;
  long missing = 0;
  std::vector<std::string> notes;  // one line each: missing frames per utterance, skipped files, …
};

// GRID (../shared/data/grid_s1): landmarks68/ID.csv (iBUG 68 points, 25 fps), audio/ID.wav,
// align/ID.align, transcripts.txt. Marks: the 20 lip points, the chin and 9 nose points;
// the nose bridge/ridge and nostril wings are the reference marks (similarity).
struct GridImportOptions {
  int limit = 0;                 // import only the first N utterances (sorted ids); 0 = all
  std::vector<std::string> ids;  // or exactly these
  // Neutral face per utterance: frames of the leading/trailing 'sil' at least
  // silence_margin_s away from speech ("silence"), or first/last 3 frames ("first_last").
  std::string neutral = "silence";
  double silence_margin_s = 0.1;
};
Status import_grid(const std::string& dir, const std::string& out, bool overwrite, const GridImportOptions& options,
                   ImportReport* report);

// Any other folder in grid_s1's layout (../shared/data/talking_pd): landmarks68/ID.csv,
// audio/ID.wav and speakers.txt ("id speaker fps" per line). Marks as GRID's; neutral face:
// the first/last 3 frames (no alignments). Clips at another rate than the corpus's are
// linearly resampled to it; video frames past the end of the audio are dropped.
struct Landmarks68ImportOptions {
  double frame_rate_hz = 0;      // 0: the clips' own rate, which must then be one
  std::vector<std::string> ids;  // import exactly these (default: all)
  std::string name;              // corpus name (default: the folder's name)
  std::string licence;           // default: "see DIR/SOURCE.txt"
};
Status import_landmarks68(const std::string& dir, const std::string& out, bool overwrite,
                          const Landmarks68ImportOptions& options, ImportReport* report);

// The marks the iBUG-68 importers (grid, landmarks68, video --landmarks mesh) write: the
// core's ibug68_layout (training/ibug68_layout.h) — names in corpus order, their MPEG-4
// feature points, the reference marks, similarity head motion, 2-D pixels — set in `info`
// (its frame rate and neutral spec are left as they are). `ibug_indices` (if given) gets
// each mark's iBUG-300W point index, in the same order.
void set_ibug68_layout(CorpusInfo* info, std::vector<int>* ibug_indices);

// Haskins IEEE EMA (../shared/data/haskins_ieee): ID_ema.csv at 100 Hz, ID.wav,
// ID_phones.lab, ID.txt. Marks: the chosen 3-D sensors, resampled to frame_rate_hz
// (binomial [1 2 1]/4 smoothing, then linear interpolation at f / frame_rate_hz).
struct EmaImportOptions {
  double frame_rate_hz = 30;
  std::vector<std::string> sensors = {"UL", "LL", "ML", "JAW"};  // files lacking one are skipped
  double silence_margin_s = 0.05;  // neutral frames: inside the leading/trailing "sp"/"sil"
};
Status import_ema(const std::string& dir, const std::string& out, bool overwrite, const EmaImportOptions& options,
                  ImportReport* report);

// The generic layout of docs/corpus.md ("Importing other data"): DIR/ID.wav + DIR/ID.csv
// with columns NAME_x, NAME_y[, NAME_z] in any order, an optional frame or t_s column,
// '#' comment lines allowed.
struct CsvImportOptions {
  double frame_rate_hz = 30;
  std::vector<std::string> reference_marks;
  std::string head_motion;    // default: similarity with reference marks, else none
  std::string neutral = "first_last";  // or "frame:ID:INDEX"
  int neutral_count = 3;
  std::string source, licence, units;
};
Status import_csv(const std::string& dir, const std::string& out, bool overwrite, const CsvImportOptions& options,
                  ImportReport* report);

// Folders of speech only (e.g. ../shared/data/speech_multi/librispeech) → an audio-only
// corpus: every .wav/.flac/.ogg/.aiff file, id = its name without extension (unique across
// the folders), speaker from the name (LibriSpeech SPEAKER-…, speechocean762's first 4 digits,
// else the part before '_' or '-'); the audio is stored as WAV at its own rate.
struct SpeechImportOptions {
  double frame_rate_hz = 25;  // the rate the corpus's features will be computed at
  std::string name = "speech";
  std::string source, licence;
};
Status import_speech(const std::vector<std::string>& dirs, const std::string& out, bool overwrite,
                     const SpeechImportOptions& options, ImportReport* report);

// Shared helpers of the importers.
// The text without lines starting with '#'.
std::string strip_comment_lines(const std::string& text);
// Frames f (of `frames` at `rate`) whose span [f/rate, (f+1)/rate) lies inside one of the
// [start, end] intervals (seconds).
std::vector<int> frames_inside(const std::vector<std::pair<double, double>>& intervals, int frames, double rate);

}  // namespace avhmm::corpus
