#include "avhmm/training/training_corpus.h"

#include <algorithm>
#include <cmath>

namespace avhmm {

int TrainingCorpus::find_utterance(const std::string& id) const {
  for (size_t i = 0; i < utterances.size(); ++i)
    if (utterances[i].id == id) return static_cast<int>(i);
  return -1;
}

namespace {

Status validate_layout(const TrainingCorpus& corpus) {
  const CorpusLayout& layout = corpus.layout;
  if (!(layout.frame_rate_hz > 0) || !std::isfinite(layout.frame_rate_hz))
    return Status::Error("corpus " + corpus.name + ": frame rate " + std::to_string(layout.frame_rate_hz) +
                         " Hz, expected a positive number");
  if (layout.audio_only) return Status::Ok();
  if (layout.marks.dim != 2 && layout.marks.dim != 3)
    return Status::Error("corpus " + corpus.name + ": marks dim " + std::to_string(layout.marks.dim) +
                         ", expected 2 or 3");
  if (layout.marks.names.empty()) return Status::Error("corpus " + corpus.name + ": no mark names");
  for (const std::string& r : layout.reference_marks)
    if (layout.marks.find(r) < 0)
      return Status::Error("corpus " + corpus.name + ": reference mark \"" + r + "\" is not one of the marks");
  if (layout.neutral.method == NeutralMethod::kFrame) {
    const int u = corpus.find_utterance(layout.neutral.utterance);
    if (u < 0)
      return Status::Error("corpus " + corpus.name + ": the neutral utterance \"" + layout.neutral.utterance +
                           "\" is not in the corpus");
  }
  if (layout.neutral.method == NeutralMethod::kFirstLast && layout.neutral.count < 1)
    return Status::Error("corpus " + corpus.name + ": neutral count " + std::to_string(layout.neutral.count) +
                         ", expected at least 1");
  return Status::Ok();
}

Status validate_audio(const CorpusLayout& layout, const TrainingUtterance& u) {
  if (!(u.sample_rate_hz > 0) || !std::isfinite(u.sample_rate_hz))
    return Status::Error("utterance " + u.id + ": sample_rate_hz " + std::to_string(u.sample_rate_hz) +
                         ", expected a positive number");
  if (u.samples.empty()) return Status::Error("utterance " + u.id + ": samples is empty");
  const auto bad = std::find_if(u.samples.begin(), u.samples.end(), [](float s) { return !std::isfinite(s); });
  if (bad != u.samples.end())
    return Status::Error("utterance " + u.id + ": samples[" + std::to_string(bad - u.samples.begin()) +
                         "] is not finite");
  if (layout.audio_only) return Status::Ok();
  const double audio_s = static_cast<double>(u.samples.size()) / u.sample_rate_hz;
  const double marks_s = static_cast<double>(u.faces.rows()) / layout.frame_rate_hz;
  if (std::abs(audio_s - marks_s) > 1.0 / layout.frame_rate_hz + 1e-9)
    return Status::Error("utterance " + u.id + ": samples last " + std::to_string(audio_s) + " s but faces " +
                         std::to_string(u.faces.rows()) + " frames at " + std::to_string(layout.frame_rate_hz) +
                         " fps = " + std::to_string(marks_s) + " s: audio and marks must agree within one frame");
  return Status::Ok();
}

}  // namespace

Status validate_training_corpus(const TrainingCorpus& corpus, const std::vector<int>* with_audio) {
  if (corpus.utterances.empty()) return Status::Error("corpus " + corpus.name + ": no utterances");
  AVHMM_RETURN_IF_ERROR(validate_layout(corpus));
  const CorpusLayout& layout = corpus.layout;
  for (const TrainingUtterance& u : corpus.utterances) {
    if (u.id.empty()) return Status::Error("corpus " + corpus.name + ": an utterance has an empty id");
    if (layout.audio_only) continue;
    if (u.faces.cols() != layout.marks.face_size())
      return Status::Error("utterance " + u.id + ": faces has " + std::to_string(u.faces.cols()) +
                           " columns, expected P·dim = " + std::to_string(layout.marks.num_marks()) + "·" +
                           std::to_string(layout.marks.dim) + " = " + std::to_string(layout.marks.face_size()));
    if (u.faces.rows() < 2)
      return Status::Error("utterance " + u.id + ": faces has " + std::to_string(u.faces.rows()) +
                           " frames, expected at least 2");
  }
  if (with_audio) {
    for (int index : *with_audio) {
      if (index < 0 || index >= static_cast<int>(corpus.utterances.size()))
        return Status::Error("corpus " + corpus.name + ": utterance index " + std::to_string(index) + " out of range");
      AVHMM_RETURN_IF_ERROR(validate_audio(layout, corpus.utterances[index]));
    }
  } else {
    for (const TrainingUtterance& u : corpus.utterances) AVHMM_RETURN_IF_ERROR(validate_audio(layout, u));
  }
  return Status::Ok();
}

Result<std::vector<int>> neutral_frames_of(const NeutralSpec& spec, const std::string& id,
                                           const std::vector<int>& listed, int frames) {
  std::vector<int> out;
  switch (spec.method) {
    case NeutralMethod::kFrame:
      if (id == spec.utterance) out.push_back(spec.frame);
      break;
    case NeutralMethod::kUtteranceFrames:
      out = listed;
      break;
    case NeutralMethod::kFirstLast:
      for (int f = 0; f < std::min(spec.count, frames); ++f) out.push_back(f);
      for (int f = std::max(frames - spec.count, spec.count); f < frames; ++f) out.push_back(f);
      break;
  }
  for (int f : out)
    if (f < 0 || f >= frames)
      return Status::Error("utterance " + id + ": neutral frame " + std::to_string(f) + " is out of range (0.." +
                           std::to_string(frames - 1) + ")");
  return out;
}

}  // namespace avhmm
