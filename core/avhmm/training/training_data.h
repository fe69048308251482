// From an in-memory corpus to what training and evaluation consume: per utterance the
// MFCC frames and the head-normalised marks with that utterance's neutral face, then the
// aligned audio-visual observation sequences [o_at; o_vt] of the AV-HMM.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/hmm/baum_welch.h"
#include "avhmm/training/training_corpus.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm {

struct UtteranceFeatures {
  std::string id;
  Eigen::MatrixXd mfcc;     // a_t [T_a, C]
  Eigen::VectorXd level;    // log RMS energy at the same frame times [T_a] (frontend/frame_energy.h)
  Eigen::MatrixXd faces;    // [T_v, P·dim], head-normalised; NaN rows = missing frames; empty if audio-only
  Eigen::VectorXd neutral;  // this utterance's f_0 [P·dim]; empty if audio-only
  // An augmented copy (train --augment): the index, in the same CorpusFeatures, of the clean
  // utterance whose state posteriors it is trained on (hmm/twin_reestimation.h); -1: its own.
  int twin_of = -1;
  int twin_group = 0;  // the copy's condition group, for Gaussians of its own (train_model.h)
};

struct CorpusFeatures {
  std::string name;
  CorpusLayout layout;
  HeadReference head;  // the reference the faces were normalised with
  std::vector<UtteranceFeatures> utterances;
};

// Features of the utterances `selected` (indices into corpus.utterances, in that order):
// MFCC with `mfcc` (its rate replaced by each utterance's) and, unless audio-only, the
// faces normalised with `head` (null: built from every utterance of the corpus, as is a
// corpus-wide neutral frame; so only the selected utterances need samples). Validates the
// corpus first (validate_training_corpus). progress(done, total) after each utterance, may
// be empty; returning false stops with the Status kTrainingCancelled (hmm/baum_welch.h).
Result<CorpusFeatures> corpus_features(const TrainingCorpus& corpus, const std::vector<int>& selected,
                                       const MfccOptions& mfcc, const HeadReference* head,
                                       const std::function<bool(int, int)>& progress = {});

// Deformations d_t = f_t − f_0(utterance) of all utterances [ΣT, P·dim].
Eigen::MatrixXd deformations(const CorpusFeatures& corpus);

// Visual coefficients o_vt [T_v, K] of one utterance (NaN rows where frames are missing).
Result<Eigen::MatrixXd> visual_coefficients(const VisualBasis& basis, const UtteranceFeatures& utterance);

// Audio observations [T_a, Da] and visual coefficients [T_v, K] aligned to T = min(T_a, T_v)
// (the corpus guarantees |T_a − T_v| ≤ 1) and cut at missing frames into joint sequences
// [T_i, Da + K] of at least min_length frames. utterance_of (may be null): the utterance
// each sequence was cut from, in order.
Result<std::vector<Eigen::MatrixXd>> joint_sequences(const std::vector<Eigen::MatrixXd>& audio,
                                                     const std::vector<Eigen::MatrixXd>& visual,
                                                     const std::vector<std::string>& ids, int min_length = 2,
                                                     std::vector<int>* utterance_of = nullptr);

}  // namespace avhmm
