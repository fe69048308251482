// `avhmm basis CORPUS -o basis.json -K 2`: the visual basis (f_0, U) of a corpus: head
// normalisation, per-utterance neutral faces as corpus.json says, PCA, symmetric FastICA.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "avhmm/corpus/basis_json.h"
#include "avhmm/corpus/corpus_faces.h"
#include "commands.h"

namespace avhmm::cli {

namespace {

struct BasisArgs {
  std::string corpus, out;
  VisualBasisOptions options;
  std::string head_motion;
};

}  // namespace

void add_basis_command(CLI::App& app) {
  auto a = std::make_shared<BasisArgs>();
  CLI::App* c = app.add_subcommand("basis", "Build the visual basis f = f_0 + U o of a corpus (PCA + symmetric FastICA)");
  c->add_option("CORPUS", a->corpus, "Corpus folder")->required();
  c->add_option("-o,--output", a->out, "basis.json to write")->required();
  c->add_option("-K,--components", a->options.num_components, "K independent components (0: by --variance)")
      ->capture_default_str();
  c->add_option("--variance", a->options.variance_fraction, "With -K 0: PCA variance fraction to keep")
      ->capture_default_str();
  c->add_option("--seed", a->options.ica.seed, "FastICA seed")->capture_default_str();
  c->add_option("--max-iterations", a->options.ica.max_iterations, "FastICA iterations")->capture_default_str();
  c->add_option("--tolerance", a->options.ica.tolerance, "FastICA tolerance")->capture_default_str();
  c->add_option("--head-motion", a->head_motion, "Override corpus.json: none, translation, rigid, similarity");
  c->callback([a] {
    corpus::CorpusInfo info = check(corpus::read_corpus_info(a->corpus));
    if (!a->head_motion.empty()) info.head_motion = check(corpus::parse_head_motion(a->head_motion));
    const corpus::CorpusFaces faces = check(corpus::load_corpus_faces(a->corpus, info, nullptr));
    VisualBasisReport report;
    const VisualBasis basis = check(build_visual_basis(info.marks, faces.head, faces.mean_neutral,
                                                       corpus::stacked_deformations(faces), a->options, &report));
    nlohmann::json build = nlohmann::json::object();
    build["corpus"] = info.name;
    build["utterances"] = info.utterances.size();
    build["frames_used"] = report.frames_used;
    build["frames_skipped"] = report.frames_skipped;
    build["pca_variance_ratio"] = std::vector<double>(report.explained_variance_ratio.data(),
                                                      report.explained_variance_ratio.data() +
                                                          report.explained_variance_ratio.size());
    build["ica_seed"] = a->options.ica.seed;
    build["ica_iterations"] = report.ica_iterations;
    build["ica_converged"] = report.ica_converged;
    build["neutral"] = "per corpus.json neutral spec; f_0 = mean of the utterances' neutral faces";
    check(corpus::write_basis(a->out, basis, build));
    std::cerr << "basis: K=" << basis.num_components() << " from " << report.frames_used << " frames ("
              << report.frames_skipped << " missing skipped), PCA explains "
              << report.explained_variance_ratio.sum() * 100 << " % of the deformation variance; FastICA "
              << (report.ica_converged ? "converged" : "did NOT converge") << " in " << report.ica_iterations
              << " iterations (last change " << report.ica_final_change << ") -> " << a->out << "\n";
  });
}

}  // namespace avhmm::cli
