#include "avhmm/pipeline/dataset.h"

#include <algorithm>
#include <numeric>

#include "avhmm/corpus/corpus_faces.h"

namespace avhmm::pipeline {

Result<UtteranceSelection::Part> parse_part(const std::string& name) {
  if (name == "all") return UtteranceSelection::Part::kAll;
  if (name == "train") return UtteranceSelection::Part::kTrain;
  if (name == "test") return UtteranceSelection::Part::kTest;
  return Status::Error("unknown part '" + name + "', expected all, train or test");
}

std::vector<int> select_utterances(const corpus::CorpusInfo& info, const UtteranceSelection& selection) {
  std::vector<int> order(info.utterances.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return info.utterances[a].id < info.utterances[b].id; });
  if (selection.part == UtteranceSelection::Part::kAll || selection.every <= 0) return order;
  std::vector<int> out;
  for (size_t position = 0; position < order.size(); ++position) {
    const bool test = static_cast<int>(position % selection.every) == selection.offset % selection.every;
    if (test == (selection.part == UtteranceSelection::Part::kTest)) out.push_back(order[position]);
  }
  return out;
}

Result<TrainingCorpus> read_training_corpus(const std::string& dir, const corpus::CorpusInfo& info,
                                            const UtteranceSelection& selection, std::vector<int>* selected) {
  *selected = select_utterances(info, selection);
  if (selected->empty()) return Status::Error(dir + ": no utterances selected");
  std::vector<bool> wanted(info.utterances.size(), false);
  for (int index : *selected) wanted[index] = true;
  return corpus::read_training_corpus(dir, info, &wanted);
}

Result<LoadedCorpus> load_corpus(const std::string& dir, const UtteranceSelection& selection,
                                 const MfccOptions& mfcc, const HeadReference* head,
                                 const std::function<void(int, int)>& progress) {
  auto info = corpus::read_corpus_info(dir);
  if (!info.ok()) return info.status();
  std::vector<int> selected;
  auto corpus = read_training_corpus(dir, *info, selection, &selected);
  if (!corpus.ok()) return corpus.status();
  auto features = corpus_features(*corpus, selected, mfcc, head, [&progress](int done, int total) {
    if (progress) progress(done, total);
    return true;
  });
  if (!features.ok()) return Status::Error(dir + ": " + features.message());
  LoadedCorpus out;
  static_cast<CorpusFeatures&>(out) = std::move(features).value();
  out.info = std::move(info).value();
  return out;
}

}  // namespace avhmm::pipeline
