// The `avhmm` command line: corpora, features, training, inversion, evaluation, export.
#include <iostream>

#include "avhmm/version.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"avhmm: speech-driven MPEG-4 face animation by AV-HMM inversion"};
  app.set_version_flag("--version", std::string("avhmm ") + avhmm::kVersion);
  app.require_subcommand(1);

  avhmm::cli::add_version_command(app);
  avhmm::cli::add_fap_command(app);
  avhmm::cli::add_corpus_command(app);
  avhmm::cli::add_basis_command(app);
  avhmm::cli::add_project_command(app);
  avhmm::cli::add_mfcc_command(app);
  avhmm::cli::add_train_command(app);
  avhmm::cli::add_eval_command(app);
  avhmm::cli::add_invert_command(app);
  avhmm::cli::add_info_command(app);
  avhmm::cli::add_loglik_command(app);
  avhmm::cli::add_track_command(app);
  avhmm::cli::add_sweep_command(app);
  avhmm::cli::add_plot_command(app);
  avhmm::cli::add_adapt_command(app);
  avhmm::cli::add_degrade_command(app);
  avhmm::cli::add_map_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const avhmm::cli::CommandFailure& failure) {
    const std::string name = app.get_subcommands().empty() ? "" : " " + app.get_subcommands().front()->get_name();
    std::cerr << "avhmm" << name << ": " << failure.message << "\n";
    return failure.exit_code;
  }
  return 0;
}
