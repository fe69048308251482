#include "avhmm/corpus/corpus_faces.h"

namespace avhmm::corpus {

Result<CorpusFaces> load_corpus_faces(const std::string& dir, const CorpusInfo& info, const HeadReference* head) {
  if (info.audio_only) return Status::Error(dir + " is an audio-only corpus: it has no marks");
  if (info.utterances.empty()) return Status::Error(dir + ": corpus.json lists no utterances");
  std::vector<Eigen::MatrixXd> raw;
  Eigen::Index total = 0;
  for (size_t i = 0; i < info.utterances.size(); ++i) {
    auto u = read_utterance(dir, info, static_cast<int>(i));
    if (!u.ok()) return u.status();
    total += u->faces.rows();
    raw.push_back(std::move(u->faces));
  }
  CorpusFaces out;
  if (head) {
    out.head = *head;
  } else {
    std::vector<int> marks;
    for (const std::string& r : info.reference_marks) marks.push_back(info.marks.find(r));
    Eigen::MatrixXd all(total, info.marks.face_size());
    Eigen::Index row = 0;
    for (const Eigen::MatrixXd& f : raw) {
      all.middleRows(row, f.rows()) = f;
      row += f.rows();
    }
    auto reference = make_head_reference(all, info.marks.dim, marks, info.head_motion);
    if (!reference.ok()) return Status::Error(dir + ": " + reference.message());
    out.head = std::move(*reference);
  }
  for (size_t i = 0; i < raw.size(); ++i) {
    auto normalised = normalize_head(out.head, info.marks.dim, raw[i]);
    if (!normalised.ok()) return Status::Error(dir + ": utterance " + info.utterances[i].id + ": " + normalised.message());
    out.faces.push_back(std::move(*normalised));
  }
  Eigen::VectorXd global;
  if (info.neutral.method == NeutralMethod::kFrame) {
    const int u = info.find_utterance(info.neutral.utterance);
    auto n = neutral_face(out.faces[u], {info.neutral.frame});
    if (!n.ok())
      return Status::Error(dir + ": the neutral frame " + std::to_string(info.neutral.frame) + " of " +
                           info.neutral.utterance + " is missing (NaN); choose another one");
    global = *n;
  }
  out.mean_neutral = Eigen::VectorXd::Zero(info.marks.face_size());
  for (size_t i = 0; i < out.faces.size(); ++i) {
    if (info.neutral.method == NeutralMethod::kFrame) {
      out.neutrals.push_back(global);
    } else {
      auto frames = neutral_frames_of(info, static_cast<int>(i), static_cast<int>(out.faces[i].rows()));
      if (!frames.ok()) return Status::Error(dir + ": " + frames.message());
      auto n = neutral_face(out.faces[i], *frames);
      if (!n.ok()) return Status::Error(dir + ": utterance " + info.utterances[i].id + ": " + n.message());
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

}  // namespace avhmm::corpus
