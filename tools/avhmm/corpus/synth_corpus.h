// `avhmm corpus synth`: a reproducible audio-visual corpus like the paper's — random orders
// of the Spanish digits "cero" … "nueve" spoken by espeak-ng (phone timing from its
// phoneme events), audio at 11025 Hz, and mouth marks at 30 fps from the articulatory
// model of docs/articulatory_model.md. Same options ⇒ byte-identical files from a fresh
// process (the CLI); see espeak_synth.h for why a second run in one process may differ.
#pragma once

#include <cstdint>
#include <string>

#include "avhmm/common/result.h"
#include "avhmm/corpus/importers.h"

namespace avhmm::corpus {

struct SynthOptions {
  std::uint64_t seed = 1;
  int utterances = 40;
  int speakers = 1;            // voices; with audio_only the paper's second corpus uses 25
  std::string voice = "es-419";
  int digits_per_utterance = 10;  // a random order of all ten digits, as in the paper
  bool audio_only = false;
  double sample_rate_hz = 11025;
  double frame_rate_hz = 30;
};

Status synthesize_corpus(const std::string& out, bool overwrite, const SynthOptions& options, ImportReport* report);

}  // namespace avhmm::corpus
