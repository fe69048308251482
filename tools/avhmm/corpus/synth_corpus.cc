#include "avhmm/corpus/synth_corpus.h"

namespace avhmm::corpus {

Status synthesize_corpus(const std::string&, bool, const SynthOptions&, ImportReport*) {
  return Status::Error("corpus synth is not built yet");
}

}  // namespace avhmm::corpus
