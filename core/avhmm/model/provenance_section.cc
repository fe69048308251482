// The "provenance" section: where a model came from (corpus, seed, iterations, final
// log-likelihood, tool version, date). Informational; only types are checked.
#include <limits>

#include "avhmm/common/json_fields.h"
#include "avhmm/model/sections.h"

namespace avhmm::model_sections {

namespace {
constexpr char kSection[] = "provenance";
}  // namespace

Json write_provenance(const Provenance& p) {
  Json s = Json::object();
  s["corpus"] = p.corpus;
  s["seed"] = p.seed;
  s["iterations"] = p.iterations;
  s["final_log_likelihood"] = p.final_log_likelihood;
  s["tool_version"] = p.tool_version;
  s["date"] = p.date;
  if (!p.notice.empty()) s["notice"] = p.notice;  // absent in models without one, as before it existed
  return s;
}

Result<Provenance> read_provenance(const Json& section) {
  AVHMM_RETURN_IF_ERROR(model_json::expect_object(section, kSection));
  Provenance p;
  Result<std::string> corpus = model_json::read_string(section, kSection, "corpus");
  if (!corpus.ok()) return corpus.status();
  p.corpus = std::move(*corpus);
  Result<std::uint64_t> seed = model_json::read_uint64(section, kSection, "seed");
  if (!seed.ok()) return seed.status();
  p.seed = *seed;
  Result<std::int64_t> iterations =
      model_json::read_int(section, kSection, "iterations", 0, std::numeric_limits<int>::max());
  if (!iterations.ok()) return iterations.status();
  p.iterations = static_cast<int>(*iterations);
  Result<double> loglik = model_json::read_number(section, kSection, "final_log_likelihood");
  if (!loglik.ok()) return loglik.status();
  p.final_log_likelihood = *loglik;
  Result<std::string> version = model_json::read_string(section, kSection, "tool_version");
  if (!version.ok()) return version.status();
  p.tool_version = std::move(*version);
  Result<std::string> date = model_json::read_string(section, kSection, "date");
  if (!date.ok()) return date.status();
  p.date = std::move(*date);
  if (section.contains("notice")) {
    Result<std::string> notice = model_json::read_string(section, kSection, "notice");
    if (!notice.ok()) return notice.status();
    p.notice = std::move(*notice);
  }
  return p;
}

}  // namespace avhmm::model_sections
