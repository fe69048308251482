// An audio-visual corpus in memory, as training consumes it: per utterance the mono
// samples and the tracked marks, plus the layout every utterance shares. No files: the
// CLI reads a corpus folder (docs/corpus.md) into this type, a page builds it from arrays.
//
// Shapes: samples [S] at sample_rate_hz; faces [T_v, P·dim], coordinate-major as
// MarkLayout (x_1..x_P, y_1..y_P(, z_1..z_P)), one video frame per row at the layout's
// frame_rate_hz, NaN rows = missing frames. Audio and marks must last the same within one
// video frame.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/visual/head_normalization.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

// How the neutral face f_0 of an utterance is chosen (docs/corpus.md, "neutral").
enum class NeutralMethod {
  kFrame,            // one explicit frame of one utterance, for the whole corpus
  kUtteranceFrames,  // each utterance's listed neutral_frames (e.g. its silent frames)
  kFirstLast,        // each utterance's first and last `count` frames
};

struct NeutralSpec {
  NeutralMethod method = NeutralMethod::kFirstLast;
  std::string utterance;  // kFrame
  int frame = 0;          // kFrame
  int count = 3;          // kFirstLast
};

// What every utterance of a corpus shares: the marks and how faces are normalised.
struct CorpusLayout {
  double frame_rate_hz = 30;                 // of the marks (video frames)
  bool audio_only = false;                   // no marks at all (a speech corpus: adaptation only)
  MarkLayout marks;                          // empty for audio-only corpora
  std::string units;                         // of the mark coordinates, e.g. "px", "mm" (informative)
  std::vector<std::string> reference_marks;  // marks that do not move with speech (head normalisation)
  HeadMotion head_motion = HeadMotion::kNone;
  NeutralSpec neutral;
  std::map<std::string, std::string> feature_points;  // mark name → MPEG-4 FP ("8.3"); empty: known names
};

struct TrainingUtterance {
  std::string id;
  std::vector<float> samples;       // mono, full scale ±1 [S]; may stay empty when not trained on
  double sample_rate_hz = 0;
  Eigen::MatrixXd faces;            // [T_v, P·dim] as tracked (not head-normalised); empty if audio-only
  std::vector<int> neutral_frames;  // NeutralMethod::kUtteranceFrames
};

struct TrainingCorpus {
  std::string name;  // stored in the model's provenance
  CorpusLayout layout;
  std::vector<TrainingUtterance> utterances;

  int find_utterance(const std::string& id) const;  // index or -1
};

// Checks what no reader of a corpus folder can have checked for an in-memory corpus, and
// names the utterance and field: the layout (dim 2 or 3, marks, reference marks among them,
// neutral spec), every utterance's faces width P·dim and at least 2 frames, and for the
// utterances in `with_audio` (indices; all when null) a positive sample rate, finite
// samples and a duration that agrees with the marks within one video frame.
Status validate_training_corpus(const TrainingCorpus& corpus, const std::vector<int>* with_audio = nullptr);

// The neutral frames of an utterance of `frames` rows under `spec`; kFrame gives the
// explicit frame only for its own utterance (empty otherwise). Fails on a frame out of range.
Result<std::vector<int>> neutral_frames_of(const NeutralSpec& spec, const std::string& id,
                                           const std::vector<int>& listed, int frames);

}  // namespace avhmm
