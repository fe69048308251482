#include "avhmm/training/training_data.h"

#include <algorithm>
#include <cmath>

#include "avhmm/frontend/frame_energy.h"
#include "avhmm/pipeline/audio_features.h"
#include "avhmm/training/corpus_faces.h"

namespace avhmm {

Result<CorpusFeatures> corpus_features(const TrainingCorpus& corpus, const std::vector<int>& selected,
                                       const MfccOptions& mfcc, const HeadReference* head,
                                       const std::function<bool(int, int)>& progress) {
  if (selected.empty()) return Status::Error("corpus " + corpus.name + ": no utterances selected");
  AVHMM_RETURN_IF_ERROR(validate_training_corpus(corpus, &selected));
  CorpusFeatures out;
  out.name = corpus.name;
  out.layout = corpus.layout;
  CorpusFaces faces;
  if (!corpus.layout.audio_only) {
    auto normalised = normalize_corpus_faces(corpus, head);
    if (!normalised.ok()) return normalised.status();
    faces = std::move(normalised).value();
    out.head = faces.head;
  }
  for (size_t i = 0; i < selected.size(); ++i) {
    const int index = selected[i];
    const TrainingUtterance& u = corpus.utterances[index];
    UtteranceFeatures features;
    features.id = u.id;
    auto cepstra = mfcc_at_rate(u.samples.data(), u.samples.size(), u.sample_rate_hz, mfcc);
    if (!cepstra.ok()) return Status::Error("utterance " + u.id + ": " + cepstra.message());
    features.mfcc = std::move(cepstra).value();
    features.level = frame_log_energy(u.samples.data(), u.samples.size(), u.sample_rate_hz, mfcc.frame_rate_hz,
                                      static_cast<int>(features.mfcc.rows()));
    if (!corpus.layout.audio_only) {
      features.faces = faces.faces[index];
      features.neutral = faces.neutrals[index];
    }
    out.utterances.push_back(std::move(features));
    if (progress && !progress(static_cast<int>(i + 1), static_cast<int>(selected.size())))
      return Status::Error(kTrainingCancelled);
  }
  return out;
}

Eigen::MatrixXd deformations(const CorpusFeatures& corpus) {
  Eigen::Index rows = 0, cols = 0;
  for (const UtteranceFeatures& u : corpus.utterances) {
    rows += u.faces.rows();
    cols = u.faces.cols();
  }
  Eigen::MatrixXd out(rows, cols);
  Eigen::Index row = 0;
  for (const UtteranceFeatures& u : corpus.utterances) {
    out.middleRows(row, u.faces.rows()) = u.faces.rowwise() - u.neutral.transpose();
    row += u.faces.rows();
  }
  return out;
}

Result<Eigen::MatrixXd> visual_coefficients(const VisualBasis& basis, const UtteranceFeatures& utterance) {
  return fit_coefficients(basis, utterance.faces, utterance.neutral);
}

Result<std::vector<Eigen::MatrixXd>> joint_sequences(const std::vector<Eigen::MatrixXd>& audio,
                                                     const std::vector<Eigen::MatrixXd>& visual,
                                                     const std::vector<std::string>& ids, int min_length,
                                                     std::vector<int>* utterance_of) {
  std::vector<Eigen::MatrixXd> out;
  if (utterance_of) utterance_of->clear();
  for (size_t u = 0; u < audio.size(); ++u) {
    const Eigen::Index frames = std::min(audio[u].rows(), visual[u].rows());
    if (std::abs(audio[u].rows() - visual[u].rows()) > 1) {
      return Status::Error("utterance " + ids[u] + ": " + std::to_string(audio[u].rows()) + " audio frames but " +
                           std::to_string(visual[u].rows()) + " video frames, expected equal within one");
    }
    Eigen::Index start = 0;
    for (Eigen::Index t = 0; t <= frames; ++t) {
      const bool gap = t == frames || !visual[u].row(t).allFinite();
      if (!gap) continue;
      if (t - start >= min_length) {
        Eigen::MatrixXd joint(t - start, audio[u].cols() + visual[u].cols());
        joint << audio[u].middleRows(start, t - start), visual[u].middleRows(start, t - start);
        out.push_back(std::move(joint));
        if (utterance_of) utterance_of->push_back(static_cast<int>(u));
      }
      start = t + 1;
    }
  }
  if (out.empty()) return Status::Error("no audio-visual frames to train on (every frame missing?)");
  return out;
}

}  // namespace avhmm
