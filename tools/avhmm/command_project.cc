// `avhmm project basis.json CORPUS -o DIR`: the visual parameters o_vt of every utterance
// (least-squares fit of the basis to its head-normalised marks), one ID.csv per utterance
// with header t_s,v1,…,vK; missing frames give NaN rows.
#include <filesystem>
#include <iostream>
#include <memory>

#include "avhmm/corpus/basis_json.h"
#include "avhmm/corpus/corpus_faces.h"
#include "avhmm/io/csv_table.h"
#include "commands.h"

namespace avhmm::cli {

void add_project_command(CLI::App& app) {
  auto basis_path = std::make_shared<std::string>();
  auto corpus_dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("project", "Visual parameters of a corpus's marks on a basis: one ID.csv per utterance");
  c->add_option("BASIS", *basis_path, "basis.json (from avhmm basis)")->required();
  c->add_option("CORPUS", *corpus_dir, "Corpus folder")->required();
  c->add_option("-o,--output", *out, "Folder for the ID.csv files")->required();
  c->callback([basis_path, corpus_dir, out] {
    const VisualBasis basis = check(corpus::read_basis(*basis_path));
    const corpus::CorpusInfo info = check(corpus::read_corpus_info(*corpus_dir));
    if (info.marks.names != basis.marks.names || info.marks.dim != basis.marks.dim)
      throw CommandFailure{*corpus_dir + " has other marks than " + *basis_path +
                           " (the basis must come from a corpus with the same mark names and dimension)"};
    const corpus::CorpusFaces faces = check(corpus::load_corpus_faces(*corpus_dir, info, &basis.head));
    std::error_code ec;
    std::filesystem::create_directories(*out, ec);
    if (ec) throw CommandFailure{"cannot create " + *out + ": " + ec.message()};
    long frames = 0, missing = 0;
    for (size_t i = 0; i < info.utterances.size(); ++i) {
      const Eigen::MatrixXd o = check(fit_coefficients(basis, faces.faces[i], faces.neutrals[i]));
      io::CsvTable table;
      table.header.push_back("t_s");
      for (int k = 0; k < basis.num_components(); ++k) table.header.push_back("v" + std::to_string(k + 1));
      table.values.resize(o.rows(), o.cols() + 1);
      for (Eigen::Index t = 0; t < o.rows(); ++t) table.values(t, 0) = t / info.frame_rate_hz;
      table.values.rightCols(o.cols()) = o;
      check(io::write_csv((std::filesystem::path(*out) / (info.utterances[i].id + ".csv")).string(), table));
      frames += o.rows();
      for (Eigen::Index t = 0; t < o.rows(); ++t) missing += o.row(t).hasNaN() ? 1 : 0;
    }
    std::cerr << "project: " << info.utterances.size() << " utterances, " << frames << " frames (" << missing
              << " missing, written as nan), K=" << basis.num_components() << " -> " << *out << "\n";
  });
}

}  // namespace avhmm::cli
