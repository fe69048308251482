// From a corpus folder to the faces the visual basis works on: every utterance's marks,
// head-normalised with one HeadReference, and each utterance's neutral face chosen as
// corpus.json's "neutral" says (a per-utterance neutral removes between-utterance
// offsets such as head pitch, which audio cannot predict; ../shared/method.md).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/visual/visual_basis.h"

namespace avhmm::corpus {

struct CorpusFaces {
  HeadReference head;
  std::vector<Eigen::MatrixXd> faces;     // per utterance [T_u, P·dim], normalised; NaN rows missing
  std::vector<Eigen::VectorXd> neutrals;  // per utterance f_0 [P·dim], normalised
  Eigen::VectorXd mean_neutral;           // the corpus's f_0: mean of the utterances' neutrals
};

// Reads all utterances of the corpus in `dir` (checking them as read_utterance does).
// `head` null: the reference is built from the corpus (corpus.json's reference_marks and
// head_motion, positions = their mean over all frames); otherwise that reference is used.
Result<CorpusFaces> load_corpus_faces(const std::string& dir, const CorpusInfo& info, const HeadReference* head);

// Rows d_t = f_t − f_0(utterance) of all utterances stacked [ΣT_u, P·dim].
Eigen::MatrixXd stacked_deformations(const CorpusFaces& faces);

}  // namespace avhmm::corpus
