// `avhmm info MODEL.json`: what a model file holds — N, M, covariance, dimensions, tc, the
// visual basis, the FAP mapping and provenance — after full validation (an invalid file
// fails with the loader's message). --json prints the summary the wasm model's info is in camelCase.
#include <cstdio>
#include <iostream>

#include "avhmm/engine/lip_sync_engine.h"
#include "avhmm/io/model_file.h"
#include "avhmm/model/model_summary.h"
#include "commands.h"

namespace avhmm::cli {
namespace {

std::string text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// "tc=3" (symmetric, as before P:F) or "P=5 past, F=1 future frames".
std::string context_text(const nlohmann::json& s) {
  const int past = s["context_past"], future = s["context_future"];
  return past == future ? "tc=" + std::to_string(past)
                        : "P=" + std::to_string(past) + " past, F=" + std::to_string(future) + " future frames";
}

// "lag L=0 (the model's), algorithmic latency 80 ms": what a live engine pays with this model.
std::string streaming_text(const Model& model) {
  const StreamingInversionOptions s = LipSyncEngineOptions::ForModel(model).inversion;
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "lag L=%d (%s), algorithmic latency %.0f ms, history H=%d, %d EM iteration%s per frame",
                s.lag_frames, model.inversion.lag_frames ? "the model's" : "the engine's default",
                1000 * streaming_latency_seconds(model, s.lag_frames), s.history_frames, s.em.max_iterations,
                s.em.max_iterations == 1 ? "" : "s");
  std::string out = buffer;
  if (model.inversion.smoothing_sigma_frames > 0) {
    std::snprintf(buffer, sizeof(buffer), "; output smoothed, sigma %.3g frames (batch and streaming)",
                  model.inversion.smoothing_sigma_frames);
    out += buffer;
  }
  return out;
}

// ", adaptive (2 s, prior 2 s, mean + variance), PCA to 24 dimensions, feature mapping of 256
// components" or "".
std::string normalization_detail(const nlohmann::json& s) {
  std::string out;
  if (s.contains("normalization_adapt")) {
    const nlohmann::json& a = s["normalization_adapt"];
    char buffer[160];
    std::snprintf(buffer, sizeof(buffer), ", adaptive (time constant %.3g s, prior %.3g s, %s)",
                  a["time_constant_s"].get<double>(), a["prior_s"].get<double>(),
                  a["variance"].get<bool>() ? "mean + variance" : "mean");
    out += buffer;
  }
  if (s.contains("projection_dim") && !s["projection_dim"].is_null())
    out += ", PCA to " + std::to_string(s["projection_dim"].get<int>()) + " dimensions";
  if (s.contains("feature_mapping_components") && !s["feature_mapping_components"].is_null())
    out += ", feature mapping of " + std::to_string(s["feature_mapping_components"].get<int>()) + " components";
  return out;
}

void print_human(const std::string& path, const Model& model, const nlohmann::json& s) {
  std::cout << path << ": avhmm model, format version " << s["format_version"] << "\n"
            << "hmm:        N=" << s["states"] << " states, M=" << s["mixtures"] << " mixtures, "
            << text(s["covariance"]) << " covariance, D=" << s["dim"] << " (audio " << s["audio_dim"] << " + visual "
            << s["visual_dim"] << ")\n"
            << "front end:  " << s["cepstra"] << " cepstra at " << s["mfcc"]["frame_rate_hz"] << " frames/s from "
            << s["mfcc"]["sample_rate_hz"] << " Hz audio, context " << context_text(s)
            << ", normalisation: " << text(s["normalization"]) << normalization_detail(s) << "\n"
            << "streaming:  " << streaming_text(model) << "\n"
            << "basis:      K=" << s["basis"]["components"] << " components over " << s["basis"]["marks"] << " marks ("
            << s["basis"]["mark_dim"] << "-D), head motion " << text(s["basis"]["head_motion"]) << "\n";
  std::cout << "marks:      ";
  for (std::size_t i = 0; i < s["basis"]["mark_names"].size(); ++i)
    std::cout << (i ? " " : "") << text(s["basis"]["mark_names"][i]);
  std::cout << "\n";
  if (s["fap_mapping"].is_null()) {
    std::cout << "FAPs:       no FAP mapping\n";
  } else {
    std::cout << "FAPs:       " << s["fap_mapping"]["feature_points"] << " feature points, FAPs "
              << s["fap_mapping"]["faps"].dump() << ", MNS0=" << text(s["fap_mapping"]["mns0"])
              << " MW0=" << text(s["fap_mapping"]["mw0"]) << "\n";
  }
  const nlohmann::json& p = s["provenance"];
  std::cout << "provenance: corpus " << text(p["corpus"]) << ", seed " << p["seed"] << ", " << p["iterations"]
            << " iterations, final log-likelihood " << p["final_log_likelihood"] << "\n"
            << "            " << text(p["tool_version"]) << ", " << text(p["date"]) << "\n";
  if (p.contains("notice")) std::cout << "notice:     " << text(p["notice"]) << "\n";
}

}  // namespace

void add_info_command(CLI::App& app) {
  CLI::App* command = app.add_subcommand("info", "Describe a model file (validating it)");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  command->add_option("model", *path, "Model file NAME.json (NAME.bin beside it)")->required();
  command->add_flag("--json", *json, "Print the summary as JSON (the same object as the wasm handle's info)");
  command->callback([path, json] {
    const Model model = check(io::read_model_file(*path));
    const nlohmann::json summary = model_summary(model);
    if (*json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      print_human(*path, model, summary);
    }
  });
}

}  // namespace avhmm::cli
