// The lip-opening score of a model on held-out utterances: how well the mouth the model
// estimates from the audio alone opens and closes with the mouth that was measured. It
// compares a model with any corpus that has lip midpoints, whatever its marks, speakers or
// frame rate (visual/lip_opening.h), and is what `avhmm eval --opening` prints and the wasm
// `lipOpeningScore` returns.
//
// Per utterance, over the frames t = 0..T_a−1 of the model's frame rate (T_a = the
// utterance's MFCC frames):
//   estimated_t = opening(f_0 + U o'_vt)   o'_vt: lip_sync_offline on its MFCC (the model's marks)
//   measured_t  = opening(marks) resampled linearly from the corpus's frame rate to the
//                 model's (t / rate_model · rate_corpus; NaN past the last mark frame or next
//                 to a missing one)
//   level_t     = log RMS energy of 25 ms around frame t (frontend/frame_energy.h)
//   r           = Pearson r(estimated, measured), level_r = r(level, measured), over the
//                 frames where both are finite (inversion/metrics.h)
// and the corpus's figures are the means of r and level_r over the utterances where both
// could be computed. At an A/V offset of k frames (rescore_lip_opening) the audio-side
// tracks at t + k are scored against measured_t.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/engine/offline_lip_sync.h"
#include "avhmm/model/model.h"
#include "avhmm/training/training_data.h"
#include "avhmm/visual/lip_opening.h"

namespace avhmm {

struct LipOpeningScoreOptions {
  // How each utterance's visual track is estimated from its audio (method, batch EM or
  // streaming); default-constructed, not the model's: pass OfflineLipSyncOptions::ForModel
  // for the model's own. Its compute_faps is ignored: the opening comes from the faces.
  OfflineLipSyncOptions inversion;
};

struct UtteranceLipOpening {
  std::string id;
  int frames = 0;             // frames with a measured opening (within the offset's overlap)
  double r = 0, level_r = 0;  // NaN when unscored (a still mouth or fewer than 3 frames)
  Eigen::VectorXd measured, estimated, level;  // [T_a] at the model's frame times (NaN: none)
};

struct LipOpeningScore {
  bool measured_inner = true;   // false: the corpus has only outer-lip midpoints
  bool estimated_inner = true;  // false: the model's marks have only outer-lip midpoints
  double mean_r = 0, mean_level_r = 0;  // over the scored utterances
  int scored = 0;                       // utterances where both r and level_r exist
  std::vector<UtteranceLipOpening> utterances;  // in the order of the corpus's
};

// The lip midpoints of a corpus's marks (its layout's feature_points, else the names avhmm
// knows, fap/fap_mapping.h). Fails naming the corpus and what is missing; cheap, so a
// caller can check a corpus with it before computing its features.
Result<LipOpeningMarks> corpus_lip_opening_marks(const std::string& corpus_name, const CorpusLayout& layout);

// The head reference to compute a corpus's features with before scoring it: the model's
// when the corpus has the model's marks (its faces then normalised as training did), else
// null (the corpus's own reference: EMA sensors, another landmark set).
const HeadReference* lip_opening_head_reference(const Model& model, const CorpusLayout& layout);

// `test`: corpus_features with the model's MFCC options and lip_opening_head_reference.
// Scores at offset 0. Fails naming what is missing when the corpus's or the model's marks
// have no lip midpoints or the corpus is audio-only, naming the utterance when its
// inversion fails, and naming the corpus when no utterance can be scored.
Result<LipOpeningScore> score_lip_opening(const Model& model, const CorpusFeatures& test,
                                          const LipOpeningScoreOptions& options);

// Rescores `score` (r, level_r, frames, the means) at an A/V offset of k frames: the
// estimated and level tracks at t + k against the measured opening at t, over the frames
// both have. k > 0 is a recording whose sound comes k frames after the lips that made it
// (a delayed sound track); the level meter's r peaks there whatever the model, so a scan
// over k is a model-free check of a corpus's sync. Fails when no utterance can be scored.
Status rescore_lip_opening(LipOpeningScore* score, int offset_frames);

}  // namespace avhmm
