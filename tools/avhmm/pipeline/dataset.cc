#include "avhmm/pipeline/dataset.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "avhmm/corpus/corpus_faces.h"
#include "avhmm/frontend/frame_energy.h"
#include "avhmm/pipeline/audio_features.h"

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

Result<LoadedCorpus> load_corpus(const std::string& dir, const UtteranceSelection& selection,
                                 const MfccOptions& mfcc, const HeadReference* head,
                                 const std::function<void(int, int)>& progress) {
  auto info = corpus::read_corpus_info(dir);
  if (!info.ok()) return info.status();
  LoadedCorpus out;
  out.info = std::move(info).value();
  const std::vector<int> indices = select_utterances(out.info, selection);
  if (indices.empty()) return Status::Error(dir + ": no utterances selected");
  std::vector<int> face_slot(out.info.utterances.size(), -1);
  corpus::CorpusFaces faces;
  if (!out.info.audio_only) {
    auto loaded = corpus::load_corpus_faces(dir, out.info, head);
    if (!loaded.ok()) return loaded.status();
    faces = std::move(loaded).value();
    out.head = faces.head;
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    const int index = indices[i];
    auto utterance = corpus::read_utterance(dir, out.info, index);
    if (!utterance.ok()) return utterance.status();
    LoadedUtterance loaded;
    loaded.id = out.info.utterances[index].id;
    const io::Audio& audio = utterance->audio;
    auto features = mfcc_at_rate(audio.samples.data(), audio.samples.size(), audio.sample_rate_hz, mfcc);
    if (!features.ok()) return Status::Error(corpus::wav_path(dir, loaded.id) + ": " + features.message());
    loaded.mfcc = std::move(features).value();
    loaded.level = frame_log_energy(audio.samples.data(), audio.samples.size(), audio.sample_rate_hz, mfcc.frame_rate_hz,
                                    static_cast<int>(loaded.mfcc.rows()));
    if (!out.info.audio_only) {
      loaded.faces = faces.faces[index];
      loaded.neutral = faces.neutrals[index];
    }
    out.utterances.push_back(std::move(loaded));
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(indices.size()));
  }
  return out;
}

Eigen::MatrixXd deformations(const LoadedCorpus& corpus) {
  Eigen::Index rows = 0, cols = 0;
  for (const LoadedUtterance& u : corpus.utterances) {
    rows += u.faces.rows();
    cols = u.faces.cols();
  }
  Eigen::MatrixXd out(rows, cols);
  Eigen::Index row = 0;
  for (const LoadedUtterance& u : corpus.utterances) {
    out.middleRows(row, u.faces.rows()) = u.faces.rowwise() - u.neutral.transpose();
    row += u.faces.rows();
  }
  return out;
}

Result<Eigen::MatrixXd> visual_coefficients(const VisualBasis& basis, const LoadedUtterance& utterance) {
  return fit_coefficients(basis, utterance.faces, utterance.neutral);
}

Result<std::vector<Eigen::MatrixXd>> joint_sequences(const std::vector<Eigen::MatrixXd>& audio,
                                                     const std::vector<Eigen::MatrixXd>& visual,
                                                     const std::vector<std::string>& ids, int min_length) {
  std::vector<Eigen::MatrixXd> out;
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
      }
      start = t + 1;
    }
  }
  if (out.empty()) return Status::Error("no audio-visual frames to train on (every frame missing?)");
  return out;
}

}  // namespace avhmm::pipeline
