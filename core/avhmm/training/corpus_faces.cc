#include "avhmm/training/corpus_faces.h"

namespace avhmm {

Result<CorpusFaces> normalize_corpus_faces(const TrainingCorpus& corpus, const HeadReference* head) {
  const CorpusLayout& layout = corpus.layout;
  if (layout.audio_only) return Status::Error("corpus " + corpus.name + " is audio-only: it has no marks");
  if (corpus.utterances.empty()) return Status::Error("corpus " + corpus.name + " has no utterances");
  CorpusFaces out;
  if (head) {
    out.head = *head;
  } else {
    Eigen::Index total = 0;
    for (const TrainingUtterance& u : corpus.utterances) total += u.faces.rows();
    std::vector<int> marks;
    for (const std::string& r : layout.reference_marks) marks.push_back(layout.marks.find(r));
    Eigen::MatrixXd all(total, layout.marks.face_size());
    Eigen::Index row = 0;
    for (const TrainingUtterance& u : corpus.utterances) {
      all.middleRows(row, u.faces.rows()) = u.faces;
      row += u.faces.rows();
    }
    auto reference = make_head_reference(all, layout.marks.dim, marks, layout.head_motion);
    if (!reference.ok()) return reference.status();
    out.head = std::move(*reference);
  }
  for (const TrainingUtterance& u : corpus.utterances) {
    auto normalised = normalize_head(out.head, layout.marks.dim, u.faces);
    if (!normalised.ok()) return Status::Error("utterance " + u.id + ": " + normalised.message());
    out.faces.push_back(std::move(*normalised));
  }
  const NeutralSpec& spec = layout.neutral;
  Eigen::VectorXd global;
  if (spec.method == NeutralMethod::kFrame) {
    const int u = corpus.find_utterance(spec.utterance);
    if (u < 0) return Status::Error("the neutral utterance \"" + spec.utterance + "\" is not in the corpus");
    auto n = neutral_face(out.faces[u], {spec.frame});
    if (!n.ok())
      return Status::Error("the neutral frame " + std::to_string(spec.frame) + " of " + spec.utterance +
                           " is missing (NaN); choose another one");
    global = *n;
  }
  out.mean_neutral = Eigen::VectorXd::Zero(layout.marks.face_size());
  for (size_t i = 0; i < out.faces.size(); ++i) {
    if (spec.method == NeutralMethod::kFrame) {
      out.neutrals.push_back(global);
    } else {
      const TrainingUtterance& u = corpus.utterances[i];
      auto frames = neutral_frames_of(spec, u.id, u.neutral_frames, static_cast<int>(out.faces[i].rows()));
      if (!frames.ok()) return frames.status();
      auto n = neutral_face(out.faces[i], *frames);
      if (!n.ok()) return Status::Error("utterance " + u.id + ": " + n.message());
      out.neutrals.push_back(std::move(*n));
    }
    out.mean_neutral += out.neutrals.back();
  }
  out.mean_neutral /= static_cast<double>(out.neutrals.size());
  return out;
}

Eigen::MatrixXd stacked_deformations(const CorpusFaces& faces) {
  Eigen::Index total = 0;
  for (const Eigen::MatrixXd& f : faces.faces) total += f.rows();
  Eigen::MatrixXd d(total, faces.mean_neutral.size());
  Eigen::Index row = 0;
  for (size_t i = 0; i < faces.faces.size(); ++i) {
    d.middleRows(row, faces.faces[i].rows()) = faces.faces[i].rowwise() - faces.neutrals[i].transpose();
    row += faces.faces[i].rows();
  }
  return d;
}

}  // namespace avhmm
