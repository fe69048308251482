// The "frontend" section: how audio becomes o_at — the MFCC options, the co-articulation
// context (tc, or P past and F future frames) and (optionally) the feature normalisation statistics.
#include <cstdint>
#include <string>
#include <type_traits>

#include "avhmm/common/json_fields.h"
#include "avhmm/common/option_fields.h"
#include "avhmm/frontend/context.h"
#include "avhmm/frontend/normalization.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {

using model_json::read_bool;
using model_json::read_int;
using model_json::read_number;

constexpr char kSection[] = "frontend";
constexpr char kMfcc[] = "frontend.mfcc";
constexpr char kNormalization[] = "frontend.normalization";

// frontend.mfcc holds one key per field of MfccOptions' table that the file stores
// (MfccOptions::Fields, FieldInfo::in_file), of the field's type: numbers, integers
// (0 .. 2^24), booleans, the dither seed as an unsigned integer, the window by name.
Json write_mfcc(const MfccOptions& o) {
  Json s = Json::object();
  MfccOptions::Fields(o, [&](const FieldInfo& f, const auto& value) {
    if (!f.in_file()) return;
    if constexpr (std::is_enum_v<std::decay_t<decltype(value)>>) s[f.name] = choice_name(value);
    else s[f.name] = value;
  });
  return s;
}

Status read_field(const Json& s, const char* key, double& out) {
  Result<double> v = read_number(s, kMfcc, key);
  if (!v.ok()) return v.status();
  out = *v;
  return Status::Ok();
}
Status read_field(const Json& s, const char* key, int& out) {
  Result<std::int64_t> v = read_int(s, kMfcc, key, 0, 1 << 24);
  if (!v.ok()) return v.status();
  out = static_cast<int>(*v);
  return Status::Ok();
}
Status read_field(const Json& s, const char* key, bool& out) {
  Result<bool> v = read_bool(s, kMfcc, key);
  if (!v.ok()) return v.status();
  out = *v;
  return Status::Ok();
}
Status read_field(const Json& s, const char* key, std::uint64_t& out) {
  Result<std::uint64_t> v = model_json::read_uint64(s, kMfcc, key);
  if (!v.ok()) return v.status();
  out = *v;
  return Status::Ok();
}
template <class Enum, class = std::enable_if_t<std::is_enum_v<Enum>>>
Status read_field(const Json& s, const char* key, Enum& out) {
  Result<std::string> name = model_json::read_string(s, kMfcc, key);
  if (!name.ok()) return name.status();
  for (const auto& c : field_choices(out)) {
    if (*name == c.name) {
      out = c.value;
      return Status::Ok();
    }
  }
  return Status::Error(std::string(kMfcc) + "." + key + " is \"" + *name + "\", expected " + choice_list(out, "\""));
}

// Every stored field, in the table's order (the first bad one is the error).
Result<MfccOptions> read_mfcc(const Json& s) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(s, kMfcc));
  MfccOptions o;
  Status status = Status::Ok();
  MfccOptions::Fields(o, [&](const FieldInfo& f, auto& value) {
    if (status.ok() && f.in_file()) status = read_field(s, f.name, value);
  });
  if (!status.ok()) return status;
  return o;
}

int cepstra(const MfccOptions& o) { return o.num_ceps + (o.include_c0 ? 1 : 0); }

}  // namespace

int stacked_audio_dim(const Model& model) { return cepstra(model.mfcc) * model.context.width(); }

int observed_audio_dim(const Model& model) {
  return model.projection ? model.projection->output_dim() : stacked_audio_dim(model);
}

Json write_frontend(const Model& model, BlobWriter& blob) {
  Json s = Json::object();
  s["mfcc"] = write_mfcc(model.mfcc);
  // A symmetric context is the number tc, as every model before P:F wrote it.
  if (model.context.is_symmetric()) s["context"] = model.context.past;
  else s["context"] = {{"past", model.context.past}, {"future", model.context.future}};
  s["cepstra"] = cepstra(model.mfcc);
  s["audio_dim"] = stacked_audio_dim(model);
  if (model.normalization) {
    const FeatureNormalization& n = *model.normalization;
    s["normalization"] = {{"mean", blob.add_vector(n.mean)}, {"stddev", blob.add_vector(n.stddev)}};
    // Written only when on, so models without it stay byte for byte what they were.
    if (n.adaptive()) {
      s["normalization"]["adapt"] = {{"prior_frames", n.adapt_prior_frames},
                                     {"time_constant_frames", n.adapt_time_constant_frames},
                                     {"variance", n.adapt_variance}};
    }
  }
  if (model.projection) {
    s["projection"] = {{"mean", blob.add_vector(model.projection->mean)},
                       {"matrix", blob.add_matrix(model.projection->matrix)}};
  }
  return s;
}

Status read_frontend(const Json& section, const BlobReader& blob, Model& model) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  Result<const Json*> mfcc_json = model_json::member(section, kSection, "mfcc");
  if (!mfcc_json.ok()) return mfcc_json.status();
  Result<MfccOptions> mfcc = read_mfcc(**mfcc_json);
  if (!mfcc.ok()) return mfcc.status();
  model.mfcc = *mfcc;
  if (const auto c = section.find("context"); c != section.end() && c->is_object()) {
    constexpr char kContext[] = "frontend.context";
    Result<std::int64_t> past = read_int(*c, kContext, "past", 0, kMaxContextFrames);
    if (!past.ok()) return past.status();
    Result<std::int64_t> future = read_int(*c, kContext, "future", 0, kMaxContextFrames);
    if (!future.ok()) return future.status();
    model.context = {static_cast<int>(*past), static_cast<int>(*future)};
  } else {
    Result<std::int64_t> tc = read_int(section, kSection, "context", 0, kMaxContextFrames);
    if (!tc.ok()) return tc.status();
    model.context = ContextWindow::symmetric(static_cast<int>(*tc));
  }
  // cepstra and audio_dim are derived; they must agree with what they are derived from.
  Result<std::int64_t> c = read_int(section, kSection, "cepstra", 1, 1 << 24);
  if (!c.ok()) return c.status();
  if (*c != cepstra(model.mfcc))
    return Status::Error("frontend.cepstra is " + std::to_string(*c) + ", expected " +
                         std::to_string(cepstra(model.mfcc)) + " (mfcc.num_ceps + include_c0)");
  Result<std::int64_t> audio_dim = read_int(section, kSection, "audio_dim", 1, 1 << 30);
  if (!audio_dim.ok()) return audio_dim.status();
  if (*audio_dim != stacked_audio_dim(model))
    return Status::Error("frontend.audio_dim is " + std::to_string(*audio_dim) + ", expected " +
                         std::to_string(stacked_audio_dim(model)) + " (cepstra × (past + future + 1))");

  if (const auto projection = section.find("projection"); projection != section.end()) {
    constexpr char kProjection[] = "frontend.projection";
    AVHMM_RETURN_IF_ERROR(model_json::expect_object(*projection, kProjection));
    std::int64_t rows = 0;
    if (const auto m = projection->find("matrix"); m != projection->end() && m->is_object()) {
      const auto shape = m->find("shape");
      if (shape != m->end() && shape->is_array() && shape->size() == 2 && (*shape)[0].is_number_integer())
        rows = (*shape)[0].get<std::int64_t>();
    }
    if (rows < 1 || rows > *audio_dim) rows = *audio_dim;  // the reader's error then names the shape
    FeatureProjection p;
    Result<Eigen::VectorXd> mean = blob.read_vector(*projection, kProjection, "mean", *audio_dim, "audio_dim");
    if (!mean.ok()) return mean.status();
    Result<Eigen::MatrixXd> matrix =
        blob.read_matrix(*projection, kProjection, "matrix", rows, *audio_dim, "[Dp, audio_dim], Dp <= audio_dim");
    if (!matrix.ok()) return matrix.status();
    p.mean = std::move(*mean);
    p.matrix = std::move(*matrix);
    model.projection = std::move(p);
  }
  const auto norm_it = section.find("normalization");
  if (norm_it == section.end()) return Status::Ok();
  const Json& norm = *norm_it;
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(norm, kNormalization));
  // Its dimension is whatever was normalised: MFCC frames (C) or stacked frames (C·(2tc+1)).
  Result<const Json*> mean_json = model_json::member(norm, kNormalization, "mean");
  if (!mean_json.ok()) return mean_json.status();
  std::int64_t dim = 0;
  if ((*mean_json)->is_object()) {
    const auto shape = (*mean_json)->find("shape");
    if (shape != (*mean_json)->end() && shape->is_array() && shape->size() == 1 && (*shape)[0].is_number_integer())
      dim = (*shape)[0].get<std::int64_t>();
  }
  if (dim != *c && dim != *audio_dim) dim = *c;  // the reader's error then names the shape
  FeatureNormalization n;
  Result<Eigen::VectorXd> mean = blob.read_vector(norm, kNormalization, "mean", dim, "cepstra or audio_dim");
  if (!mean.ok()) return mean.status();
  Result<Eigen::VectorXd> stddev = blob.read_vector(norm, kNormalization, "stddev", dim, "the size of mean");
  if (!stddev.ok()) return stddev.status();
  n.mean = std::move(*mean);
  n.stddev = std::move(*stddev);
  if (const auto adapt = norm.find("adapt"); adapt != norm.end()) {
    constexpr char kAdapt[] = "frontend.normalization.adapt";
    AVHMM_RETURN_IF_ERROR(model_json::expect_object(*adapt, kAdapt));
    Result<double> prior = model_json::read_number(*adapt, kAdapt, "prior_frames");
    if (!prior.ok()) return prior.status();
    Result<double> tau = model_json::read_number(*adapt, kAdapt, "time_constant_frames");
    if (!tau.ok()) return tau.status();
    Result<bool> variance = model_json::read_bool(*adapt, kAdapt, "variance");
    if (!variance.ok()) return variance.status();
    if (!(*tau >= 1))
      return Status::Error(std::string(kAdapt) + ".time_constant_frames is " + std::to_string(*tau) + ", expected >= 1");
    n.adapt_prior_frames = *prior;
    n.adapt_time_constant_frames = *tau;
    n.adapt_variance = *variance;
  }
  model.normalization = std::move(n);
  return Status::Ok();
}

Status validate_frontend(const Model& model) {
  const Status mfcc = validate(model.mfcc);
  if (!mfcc.ok()) return Status::Error("frontend." + mfcc.message());
  if (model.projection) {
    const Status p = validate(*model.projection);
    if (!p.ok()) return Status::Error("frontend." + p.message());
    if (model.projection->input_dim() != stacked_audio_dim(model) ||
        model.projection->output_dim() > stacked_audio_dim(model))
      return Status::Error("frontend.projection is " + std::to_string(model.projection->output_dim()) + "x" +
                           std::to_string(model.projection->input_dim()) + ", expected Dp x " +
                           std::to_string(stacked_audio_dim(model)) + " (audio_dim) with Dp <= audio_dim");
  }
  if (const Status c = validate(model.context); !c.ok()) return Status::Error("frontend." + c.message());
  if (model.normalization) {
    // Values are the front end's rules; which dimension they cover is the model file's.
    const Status values = validate(*model.normalization);
    if (!values.ok()) return Status::Error("frontend." + values.message());
    const FeatureNormalization& n = *model.normalization;
    const int c = cepstra(model.mfcc);
    if (n.dim() != c && n.dim() != stacked_audio_dim(model))
      return Status::Error("frontend.normalization has " + std::to_string(n.dim()) + " dimensions, expected " +
                           std::to_string(c) + " (cepstra) or " + std::to_string(stacked_audio_dim(model)) +
                           " (audio_dim)");
  }
  return Status::Ok();
}

}  // namespace avhmm::model_sections
