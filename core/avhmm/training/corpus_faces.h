// From a corpus's tracked marks to the faces the visual basis works on: every utterance's
// marks head-normalised with one HeadReference, and each utterance's neutral face chosen as
// the layout's NeutralSpec says (a per-utterance neutral removes between-utterance offsets
// such as head pitch, which audio cannot predict; docs/corpus.md, "neutral").
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/training/training_corpus.h"
#include "avhmm/visual/head_normalization.h"

namespace avhmm {

struct CorpusFaces {
  HeadReference head;
  std::vector<Eigen::MatrixXd> faces;     // per utterance [T_u, P·dim], normalised; NaN rows missing
  std::vector<Eigen::VectorXd> neutrals;  // per utterance f_0 [P·dim], normalised
  Eigen::VectorXd mean_neutral;           // the corpus's f_0: mean of the utterances' neutrals
};

// Normalises the faces of every utterance of `corpus` (samples are not used). `head` null:
// the reference is built from the corpus (the layout's reference_marks and head_motion,
// positions = their mean over all frames of all utterances); otherwise that reference is used.
Result<CorpusFaces> normalize_corpus_faces(const TrainingCorpus& corpus, const HeadReference* head);

// Rows d_t = f_t − f_0(utterance) of all utterances stacked [ΣT_u, P·dim].
Eigen::MatrixXd stacked_deformations(const CorpusFaces& faces);

}  // namespace avhmm
