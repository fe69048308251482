// From a corpus folder to what training and evaluation consume: the folder read into the
// core's in-memory corpus (training/training_corpus.h) and turned into per-utterance
// features by the core (training/training_data.h), with the folder's corpus.json kept
// beside them for what only the tools use (lip-opening marks, audio-only checks).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/frontend/mfcc_options.h"
#include "avhmm/training/training_data.h"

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

using LoadedUtterance = UtteranceFeatures;

struct LoadedCorpus : CorpusFeatures {
  corpus::CorpusInfo info;
};

// Reads the corpus in `dir` with the samples of the selected utterances only (the faces of
// all: the head reference and a corpus-wide neutral frame come from every utterance).
// `selected` receives the selected indices into the result's utterances.
Result<TrainingCorpus> read_training_corpus(const std::string& dir, const corpus::CorpusInfo& info,
                                            const UtteranceSelection& selection, std::vector<int>* selected);

// Reads the selected utterances: MFCC with `mfcc` (its rate replaced by each file's) and,
// unless audio-only, the faces normalised with `head` (null: the corpus's own reference).
// progress(done, total) after each utterance, may be empty.
Result<LoadedCorpus> load_corpus(const std::string& dir, const UtteranceSelection& selection,
                                 const MfccOptions& mfcc, const HeadReference* head,
                                 const std::function<void(int, int)>& progress = {});

}  // namespace avhmm::pipeline
