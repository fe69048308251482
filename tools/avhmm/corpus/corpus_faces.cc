#include "avhmm/corpus/corpus_faces.h"

namespace avhmm::corpus {

CorpusLayout corpus_layout(const CorpusInfo& info) {
  CorpusLayout layout;
  layout.frame_rate_hz = info.frame_rate_hz;
  layout.audio_only = info.audio_only;
  layout.marks = info.marks;
  layout.units = info.units;
  layout.reference_marks = info.reference_marks;
  layout.head_motion = info.head_motion;
  layout.neutral = info.neutral;
  layout.feature_points = info.feature_points;
  return layout;
}

Result<TrainingCorpus> read_training_corpus(const std::string& dir, const CorpusInfo& info,
                                            const std::vector<bool>* keep_audio) {
  if (info.utterances.empty()) return Status::Error(dir + ": corpus.json lists no utterances");
  TrainingCorpus out;
  out.name = info.name;
  out.layout = corpus_layout(info);
  for (size_t i = 0; i < info.utterances.size(); ++i) {
    const bool audio = !keep_audio || (*keep_audio)[i];
    TrainingUtterance t;
    t.id = info.utterances[i].id;
    t.neutral_frames = info.utterances[i].neutral_frames;
    if (audio || !info.audio_only) {
      auto u = read_utterance(dir, info, static_cast<int>(i));
      if (!u.ok()) return u.status();
      t.faces = std::move(u->faces);
      if (audio) {
        t.samples = std::move(u->audio.samples);
        t.sample_rate_hz = u->audio.sample_rate_hz;
      }
    }
    out.utterances.push_back(std::move(t));
  }
  return out;
}

Result<CorpusFaces> load_corpus_faces(const std::string& dir, const CorpusInfo& info, const HeadReference* head) {
  if (info.audio_only) return Status::Error(dir + " is an audio-only corpus: it has no marks");
  const std::vector<bool> no_audio(info.utterances.size(), false);
  auto corpus = read_training_corpus(dir, info, &no_audio);
  if (!corpus.ok()) return corpus.status();
  auto faces = normalize_corpus_faces(*corpus, head);
  if (!faces.ok()) return Status::Error(dir + ": " + faces.message());
  return faces;
}

}  // namespace avhmm::corpus
