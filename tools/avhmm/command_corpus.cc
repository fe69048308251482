// `avhmm corpus import grid|landmarks68|ema|csv|speech|session`, `avhmm corpus info`, `avhmm corpus synth`: making
// and inspecting corpus folders (docs/corpus.md).
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "avhmm/corpus/corpus.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/corpus/import_session.h"
#include "avhmm/corpus/synth_corpus.h"
#include "commands.h"

namespace avhmm::cli {

namespace {

void print_report(const std::string& out, const corpus::ImportReport& report) {
  for (const std::string& note : report.notes) std::cerr << "  " << note << "\n";
  std::cerr << "wrote " << out << ": " << report.utterances << " utterances, " << report.frames << " frames, "
            << report.missing << " missing\n";
}

struct ImportArgs {
  std::string dir, out;
  bool force = false;
};

void add_common(CLI::App* c, ImportArgs& a) {
  c->add_option("DIR", a.dir, "Source folder")->required();
  c->add_option("-o,--output", a.out, "Corpus folder to write")->required();
  c->add_flag("--force", a.force, "Replace the output folder if it exists");
}

void add_import(CLI::App& corpus) {
  CLI::App* import = corpus.add_subcommand("import", "Import a data set into the corpus layout");
  import->require_subcommand(1);

  auto grid_args = std::make_shared<ImportArgs>();
  auto grid = std::make_shared<corpus::GridImportOptions>();
  CLI::App* g = import->add_subcommand("grid", "GRID speaker folder (../shared/data/grid_s1): iBUG-68 landmarks, 25 fps");
  add_common(g, *grid_args);
  g->add_option("--limit", grid->limit, "Import only the first N utterances (sorted ids)");
  g->add_option("--ids", grid->ids, "Import exactly these utterance ids")->delimiter(',');
  g->add_option("--neutral", grid->neutral, "Neutral face per utterance: silence (frames in the leading/trailing sil) or first_last")
      ->capture_default_str();
  g->callback([grid_args, grid] {
    corpus::ImportReport report;
    check(corpus::import_grid(grid_args->dir, grid_args->out, grid_args->force, *grid, &report));
    print_report(grid_args->out, report);
  });

  auto l68_args = std::make_shared<ImportArgs>();
  auto l68 = std::make_shared<corpus::Landmarks68ImportOptions>();
  CLI::App* l = import->add_subcommand(
      "landmarks68", "Folder in grid_s1's layout with speakers.txt (../shared/data/talking_pd): iBUG-68 landmarks, any fps");
  add_common(l, *l68_args);
  l->add_option("--frame-rate", l68->frame_rate_hz, "Corpus frame rate; clips at other rates are resampled (default: the clips' one rate)");
  l->add_option("--ids", l68->ids, "Import exactly these clip ids")->delimiter(',');
  l->add_option("--name", l68->name, "Corpus name (default: the folder's name)");
  l->add_option("--licence", l68->licence, "Licence text (default: see DIR/SOURCE.txt)");
  l->callback([l68_args, l68] {
    corpus::ImportReport report;
    check(corpus::import_landmarks68(l68_args->dir, l68_args->out, l68_args->force, *l68, &report));
    print_report(l68_args->out, report);
  });

  auto ema_args = std::make_shared<ImportArgs>();
  auto ema = std::make_shared<corpus::EmaImportOptions>();
  CLI::App* e = import->add_subcommand("ema", "Haskins EMA folder (../shared/data/haskins_ieee): 3-D sensors at 100 Hz");
  add_common(e, *ema_args);
  e->add_option("--frame-rate", ema->frame_rate_hz, "Video frame rate to resample to (Hz)")->capture_default_str();
  e->add_option("--sensors", ema->sensors, "Sensors to use as marks (UL LL ML JAW JAWL TT TB TR)")->delimiter(',');
  e->callback([ema_args, ema] {
    corpus::ImportReport report;
    check(corpus::import_ema(ema_args->dir, ema_args->out, ema_args->force, *ema, &report));
    print_report(ema_args->out, report);
  });

  auto csv_args = std::make_shared<ImportArgs>();
  auto csv = std::make_shared<corpus::CsvImportOptions>();
  CLI::App* c = import->add_subcommand("csv", "Generic folder of ID.wav + ID.csv (NAME_x, NAME_y[, NAME_z] columns; docs/corpus.md)");
  add_common(c, *csv_args);
  c->add_option("--frame-rate", csv->frame_rate_hz, "Frame rate of the marks (Hz)")->capture_default_str();
  c->add_option("--reference", csv->reference_marks, "Reference marks that do not move with speech")->delimiter(',');
  c->add_option("--head-motion", csv->head_motion, "none, translation, rigid or similarity (default: similarity with references)");
  c->add_option("--neutral", csv->neutral, "first_last or frame:ID:INDEX")->capture_default_str();
  c->add_option("--neutral-count", csv->neutral_count, "Frames at each end for first_last")->capture_default_str();
  c->add_option("--source", csv->source, "Where the data come from");
  c->add_option("--licence", csv->licence, "Licence text");
  c->add_option("--units", csv->units, "Units of the coordinates (px, mm, …)");
  c->callback([csv_args, csv] {
    corpus::ImportReport report;
    check(corpus::import_csv(csv_args->dir, csv_args->out, csv_args->force, *csv, &report));
    print_report(csv_args->out, report);
  });

  auto speech_dirs = std::make_shared<std::vector<std::string>>();
  auto speech_args = std::make_shared<ImportArgs>();
  auto speech = std::make_shared<corpus::SpeechImportOptions>();
  CLI::App* sp = import->add_subcommand("speech", "Folders of speech only (.wav/.flac): an audio-only corpus for stage 2");
  sp->add_option("DIR", *speech_dirs, "Source folders")->required();
  sp->add_option("-o,--output", speech_args->out, "Corpus folder to write")->required();
  sp->add_flag("--force", speech_args->force, "Replace the output folder if it exists");
  sp->add_option("--frame-rate", speech->frame_rate_hz, "Frame rate of the features (Hz)")->capture_default_str();
  sp->add_option("--name", speech->name, "Corpus name")->capture_default_str();
  sp->add_option("--source", speech->source, "Where the data come from");
  sp->add_option("--licence", speech->licence, "Licence text");
  sp->callback([speech_dirs, speech_args, speech] {
    corpus::ImportReport report;
    check(corpus::import_speech(*speech_dirs, speech_args->out, speech_args->force, *speech, &report));
    print_report(speech_args->out, report);
  });

  auto session_args = std::make_shared<ImportArgs>();
  auto session = std::make_shared<corpus::SessionImportOptions>();
  CLI::App* se = import->add_subcommand(
      "session", "A take the page saved (Save recording: NAME-session.zip, or the folder it unpacks to; docs/session-format.md)");
  add_common(se, *session_args);
  se->add_option("--held-out", session->held_out_dir, "Also write the sentences the page holds out and scores on as a corpus here");
  se->add_flag("--all", session->all, "Every sentence with a face into the corpus (no held-out split)");
  se->add_option("--name", session->name, "Corpus name (default: the session's)");
  se->callback([session_args, session] {
    corpus::ImportReport report;
    check(corpus::import_session(session_args->dir, session_args->out, session_args->force, *session, &report));
    print_report(session_args->out, report);
  });

  add_corpus_import_video(import);
}

void add_info(CLI::App& corpus) {
  auto dir = std::make_shared<std::string>();
  CLI::App* info = corpus.add_subcommand("info", "Print a corpus folder's utterances, frames, duration, missing frames, marks");
  info->add_option("DIR", *dir, "Corpus folder")->required();
  info->callback([dir] {
    const corpus::CorpusInfo c = check(corpus::read_corpus_info(*dir));
    std::cout << "corpus " << c.name << " (" << *dir << ")\n"
              << "  frame rate " << c.frame_rate_hz << " fps" << (c.audio_only ? ", audio only" : "") << "\n";
    if (!c.audio_only) {
      std::cout << "  marks " << c.marks.num_marks() << " x " << c.marks.dim << "-D (" << c.units << "):";
      for (const std::string& n : c.marks.names) std::cout << " " << n;
      std::cout << "\n  reference marks:";
      for (const std::string& n : c.reference_marks) std::cout << " " << n;
      std::cout << " (head motion " << head_motion_name(c.head_motion) << ")\n";
    }
    long frames = 0, missing = 0;
    double seconds = 0, rate = 0;
    int with_missing = 0;
    for (size_t i = 0; i < c.utterances.size(); ++i) {
      const corpus::Utterance u = check(corpus::read_utterance(*dir, c, static_cast<int>(i)));
      seconds += u.audio.samples.size() / u.audio.sample_rate_hz;
      rate = u.audio.sample_rate_hz;
      if (c.audio_only) continue;
      const std::vector<int> m = corpus::missing_frames(u.faces);
      frames += u.faces.rows();
      missing += static_cast<long>(m.size());
      if (!m.empty()) {
        ++with_missing;
        std::cout << "  " << u.info->id << ": " << m.size() << " missing frame(s):";
        for (int f : m) std::cout << " " << f;
        std::cout << "\n";
      }
    }
    std::cout << "  utterances " << c.utterances.size() << ", audio " << std::fixed << std::setprecision(1) << seconds
              << " s at " << std::setprecision(0) << rate << " Hz";
    if (!c.audio_only)
      std::cout << ", frames " << frames << ", missing " << missing << " in " << with_missing << " utterance(s)";
    std::cout << "\n";
    if (!c.source.empty()) std::cout << "  source: " << c.source << "\n";
    if (!c.licence.empty()) std::cout << "  licence: " << c.licence << "\n";
  });
}

void add_synth(CLI::App& corpus) {
  auto options = std::make_shared<corpus::SynthOptions>();
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  CLI::App* s = corpus.add_subcommand("synth", "Synthesise a Spanish-digits audio-visual corpus (espeak-ng + articulatory model)");
  s->add_option("-o,--output", *out, "Corpus folder to write")->required();
  s->add_flag("--force", *force, "Replace the output folder if it exists");
  s->add_option("--seed", options->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  s->add_option("--utterances", options->utterances, "Number of utterances")->capture_default_str();
  s->add_option("--speakers", options->speakers, "Number of voices (espeak-ng variants, pitch, rate)")->capture_default_str();
  s->add_option("--voice", options->voice, "espeak-ng voice (es, es-419)")->capture_default_str();
  s->add_option("--digits", options->digits_per_utterance, "Digits per utterance")->capture_default_str();
  s->add_flag("--audio-only", options->audio_only, "No marks: the multi-speaker speech-only corpus");
  s->callback([options, out, force] {
    corpus::ImportReport report;
    check(corpus::synthesize_corpus(*out, *force, *options, &report));
    print_report(*out, report);
  });
}

}  // namespace

void add_corpus_command(CLI::App& app) {
  CLI::App* corpus = app.add_subcommand("corpus", "Corpus folders: import, synthesise, inspect (docs/corpus.md)");
  corpus->require_subcommand(1);
  add_import(*corpus);
  add_info(*corpus);
  add_synth(*corpus);
}

}  // namespace avhmm::cli
