// From a corpus folder to what training and evaluation consume: per utterance the MFCC
// frames and the head-normalised marks with that utterance's neutral face, then the
// aligned audio-visual observation sequences [o_at; o_vt] of the AV-HMM.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/frontend/normalization.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm::pipeline {

// Which utterances of a corpus, by position in id order: all, or a train/test split that
// puts every `every`-th utterance (starting at `offset`) in the test part. GRID's split in
// the issue is every = 5, offset = 0.
struct UtteranceSelection {
  enum class Part { kAll, kTrain, kTest };
  Part part = Part::kAll;
  int every = 5;
  int offset = 0;
};
Result<UtteranceSelection::Part> parse_part(const std::string& name);  // all | train | test
// Indices into info.utterances, in id order.
std::vector<int> select_utterances(const corpus::CorpusInfo& info, const UtteranceSelection& selection);

struct LoadedUtterance {
  std::string id;
  Eigen::MatrixXd mfcc;     // a_t [T_a, C]
  Eigen::VectorXd level;    // log RMS energy at the same frame times [T_a] (frontend/frame_energy.h)
  Eigen::MatrixXd faces;    // [T_v, P·dim], head-normalised; NaN rows = missing frames; empty if audio-only
  Eigen::VectorXd neutral;  // this utterance's f_0 [P·dim]; empty if audio-only
};

struct LoadedCorpus {
  corpus::CorpusInfo info;
  HeadReference head;  // the reference the faces were normalised with
  std::vector<LoadedUtterance> utterances;
};

// Reads the selected utterances: MFCC with `mfcc` (its rate replaced by each file's) and,
// unless audio-only, the faces normalised with `head` (null: the corpus's own reference).
// progress(done, total) after each utterance, may be empty.
Result<LoadedCorpus> load_corpus(const std::string& dir, const UtteranceSelection& selection,
                                 const MfccOptions& mfcc, const HeadReference* head,
                                 const std::function<void(int, int)>& progress = {});

// Deformations d_t = f_t − f_0(utterance) of all loaded utterances [ΣT, P·dim].
Eigen::MatrixXd deformations(const LoadedCorpus& corpus);

// Visual coefficients o_vt [T_v, K] of one utterance (NaN rows where frames are missing).
Result<Eigen::MatrixXd> visual_coefficients(const VisualBasis& basis, const LoadedUtterance& utterance);

// Audio observations [T_a, Da] and visual coefficients [T_v, K] aligned to T = min(T_a, T_v)
// (the corpus guarantees |T_a − T_v| ≤ 1) and cut at missing frames into joint sequences
// [T_i, Da + K] of at least min_length frames.
Result<std::vector<Eigen::MatrixXd>> joint_sequences(const std::vector<Eigen::MatrixXd>& audio,
                                                     const std::vector<Eigen::MatrixXd>& visual,
                                                     const std::vector<std::string>& ids, int min_length = 2);

}  // namespace avhmm::pipeline
