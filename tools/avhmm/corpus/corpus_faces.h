// From a corpus folder to the core's in-memory corpus (training/training_corpus.h) and to
// the head-normalised faces the visual basis works on (training/corpus_faces.h): the files
// are read here, the arithmetic is the core's.
#pragma once

#include <string>
#include <vector>

#include "avhmm/common/result.h"
#include "avhmm/corpus/corpus.h"
#include "avhmm/training/corpus_faces.h"
#include "avhmm/training/training_corpus.h"

namespace avhmm::corpus {

using avhmm::CorpusFaces;
using avhmm::stacked_deformations;

// corpus.json's layout fields as the core's CorpusLayout.
CorpusLayout corpus_layout(const CorpusInfo& info);

// Reads the corpus in `dir` (checking every utterance as read_utterance does) into the
// core's type, one entry per utterance of `info` in its order: faces always (unless
// audio-only), samples only where keep_audio[i] (all when null). An audio-only corpus's
// utterances without audio are not read at all (id only).
Result<TrainingCorpus> read_training_corpus(const std::string& dir, const CorpusInfo& info,
                                            const std::vector<bool>* keep_audio = nullptr);

// Reads all utterances of the corpus in `dir` and normalises their faces
// (normalize_corpus_faces: `head` null builds the reference from the corpus).
Result<CorpusFaces> load_corpus_faces(const std::string& dir, const CorpusInfo& info, const HeadReference* head);

}  // namespace avhmm::corpus
