// One writer, one reader and one validator per section of the model file (models/FORMAT.md):
// the top-level load_model / serialize_model (model_file.cc) only sequence them. Readers
// check structure (types, shapes, blob bounds, finiteness); validators check meaning
// (probabilities, positive definiteness, dimensions agreeing across sections) and run on
// both load and save, so what is written always loads.
#pragma once

#include <nlohmann/json.hpp>

#include "avhmm/common/result.h"
#include "avhmm/model/blob.h"
#include "avhmm/model/model.h"

namespace avhmm::model_sections {

using Json = nlohmann::json;
using model_blob::BlobReader;
using model_blob::BlobWriter;

// "hmm": N, M, covariance type, dimensions, π, A, c, μ, Σ.
Json write_hmm(const AvHmm& av, BlobWriter& blob);
Result<AvHmm> read_hmm(const Json& section, const BlobReader& blob);
Status validate_hmm(const AvHmm& av);

// "fap_mapping" (optional): the FAP mapping of the basis's marks.
Json write_fap(const FapMapping& mapping);
Result<FapMapping> read_fap(const Json& section);
Status validate_fap(const Model& model);

// "provenance": corpus, seed, iterations, final log-likelihood, tool version, date.
Json write_provenance(const Provenance& provenance);
Result<Provenance> read_provenance(const Json& section);

// "frontend": MFCC options, context (tc or P:F), optional normalisation statistics.
Json write_frontend(const Model& model, BlobWriter& blob);
Status read_frontend(const Json& section, const BlobReader& blob, Model& model);
Status validate_frontend(const Model& model);
// The dimension of the stacked frames: cepstra × (P + F + 1).
int stacked_audio_dim(const Model& model);
// The dimension of o_at the front end produces: the projection's Dp, else the stacked one.
int observed_audio_dim(const Model& model);

// "feature_mapping" (optional, format version 3): the noisy → clean mapping of the MFCC frames.
Json write_mapping(const FeatureMapping& mapping, BlobWriter& blob);
Result<FeatureMapping> read_mapping(const Json& section, const BlobReader& blob);
Status validate_mapping(const Model& model);

// "inversion" (optional): the streaming lag the model was chosen with.
bool has_inversion(const InversionDefaults& defaults);  // false: the section is not written
Json write_inversion(const InversionDefaults& defaults);
Result<InversionDefaults> read_inversion(const Json& section);
Status validate_inversion(const InversionDefaults& defaults);

// "visual": mark names, f_0, U, head reference. Validation also checks K = hmm.visual_dim.
Json write_visual(const VisualBasis& basis, BlobWriter& blob);
Result<VisualBasis> read_visual(const Json& section, const BlobReader& blob);
Status validate_visual(const Model& model);

}  // namespace avhmm::model_sections
