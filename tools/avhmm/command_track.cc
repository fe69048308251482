// `avhmm track VIDEO -o OUT.marks.csv`: the coloured marks of a video, one row per frame
// (docs/tracking.md), with the sound track beside it; and `avhmm corpus import video`,
// which makes a corpus entry of each video (coloured marks, or the face mesh with --landmarks mesh).
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "avhmm/corpus/import_video_mesh.h"
#include "avhmm/io/audio_file.h"
#include "avhmm/tracking/video_audio.h"
#include "avhmm/tracking/video_import.h"
#include "commands.h"
#include "track_flags.h"

namespace avhmm::cli {

namespace {

// OUT.marks.csv → OUT.wav; any other name → NAME.wav beside it.
std::string audio_path_for(const std::string& marks_path) {
  const std::string suffix = ".marks.csv";
  if (marks_path.size() > suffix.size() && marks_path.compare(marks_path.size() - suffix.size(), suffix.size(), suffix) == 0)
    return marks_path.substr(0, marks_path.size() - suffix.size()) + ".wav";
  return std::filesystem::path(marks_path).replace_extension(".wav").string();
}

}  // namespace

void add_track_command(CLI::App& app) {
  struct Flags {
    std::string video, output, audio, losses;
    bool no_audio = false;
    TrackFlags track;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* c = app.add_subcommand("track", "Track coloured marks in a video: CSV frame,x1..xP,y1..yP (pixels) + its audio");
  c->add_option("VIDEO", flags->video, "Video file (anything FFmpeg decodes)")->required();
  c->add_option("-o,--output", flags->output, "Marks CSV to write (OUT.marks.csv)")->required();
  c->add_option("--audio", flags->audio, "Where the sound track goes (default: OUT.wav beside the marks)");
  c->add_flag("--no-audio", flags->no_audio, "Do not extract the sound track");
  c->add_option("--losses", flags->losses, "Also write the losses as CSV: mark,first_frame,last_frame,interpolated");
  flags->track.add(c);
  c->callback([flags] {
    flags->track.resolve();
    const tracking::VideoTrack video = check(tracking::track_video(flags->video, flags->track.options));
    const tracking::TrackResult& track = video.track;
    check(tracking::write_track_csv(flags->output, track));
    if (!flags->losses.empty()) check(tracking::write_losses_csv(flags->losses, track));
    int lost_frames = 0;
    for (const auto& row : track.state)
      for (tracking::MarkState s : row) lost_frames += s != tracking::MarkState::kMeasured;
    for (const std::string& line : tracking::describe_losses(track, flags->track.options.tracker.max_gap_frames))
      std::cerr << "  " << line << "\n";
    std::cout << "wrote " << flags->output << ": " << track.num_frames() << " frames at " << video.frame_rate_hz << " fps, "
              << track.num_marks() << " marks, " << track.losses.size() << " losses (" << lost_frames << " mark-frames), "
              << track.extra_blobs << " unmatched blobs\n";
    if (flags->no_audio) return;
    const std::string audio_path = flags->audio.empty() ? audio_path_for(flags->output) : flags->audio;
    auto audio = tracking::extract_audio(flags->video);
    if (!audio.ok()) {
      // The marks are the command's product; a silent video still has them.
      if (!flags->audio.empty()) throw CommandFailure{audio.message()};
      std::cerr << "no audio written: " << audio.message() << "\n";
      return;
    }
    check(io::write_wav(audio_path, *audio));
    std::cout << "wrote " << audio_path << ": " << audio->samples.size() / audio->sample_rate_hz << " s at "
              << audio->sample_rate_hz << " Hz\n";
  });
}

void add_corpus_import_video(CLI::App* import) {
  struct Flags {
    std::vector<std::string> inputs;
    std::string out;
    bool force = false;
    TrackFlags track;
    tracking::VideoImportOptions import;
    std::string landmarks = "marks";
    corpus::MeshVideoImportOptions mesh;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* v = import->add_subcommand(
      "video", "Videos of a speaker, one utterance per file: coloured marks, or a plain face with --landmarks mesh (docs/tracking.md)");
  v->add_option("--landmarks", flags->landmarks,
                "marks: track coloured marks; mesh: the MediaPipe face mesh in headless Chromium, marks named as the GRID importer's")
      ->check(CLI::IsMember({"marks", "mesh"}))
      ->capture_default_str();
  v->add_option("--frame-rate", flags->mesh.frame_rate_hz,
                "--landmarks mesh: resample the frames to this constant rate before tracking (fps; default: the video's own, "
                "or, when its frame times wander, its average rate after tracking)");
  v->add_option("--sample-rate", flags->mesh.sample_rate_hz, "--landmarks mesh: audio rate of the corpus (Hz; 0 = the video's own)")
      ->capture_default_str();
  v->add_option("--max-missing", flags->mesh.max_missing_fraction,
                "--landmarks mesh: largest fraction of frames without a face before a video is refused")
      ->capture_default_str();
  v->add_flag("!--plain-mesh", flags->mesh.refine_lips,
              "--landmarks mesh: the mesh without its lip and eye refinement (refineLandmarks off)");
  v->add_option("--keep-landmarks", flags->mesh.landmarks_dir,
                "--landmarks mesh: keep the tracker's 468-vertex CSVs (ID.mesh.csv) in this folder");
  v->add_option("VIDEO", flags->inputs, "Video files or folders of them")->required();
  v->add_option("-o,--output", flags->out, "Corpus folder to write")->required();
  v->add_flag("--force", flags->force, "Replace the output folder if it exists");
  v->add_option("--names", flags->import.names, "Mark names in track order (default mark1..markP)")->delimiter(',');
  v->add_option("--neutral-count", flags->import.neutral_count, "Neutral face: this many first and last frames per video")
      ->capture_default_str();
  v->add_option("--source", flags->import.source, "Where the videos come from");
  v->add_option("--licence", flags->import.licence, "Licence text");
  flags->track.add(v);
  v->callback([flags] {
    if (flags->landmarks == "mesh") {
      corpus::MeshVideoImportOptions& mesh = flags->mesh;
      const char* script = std::getenv("AVHMM_MESH_TRACKER");
      mesh.tracker_script = script && *script ? script : AVHMM_SOURCE_DIR "/tools/track/mesh_landmarks.mjs";
      mesh.neutral_count = flags->import.neutral_count;
      mesh.source = flags->import.source;
      mesh.licence = flags->import.licence;
      if (!flags->track.quiet) mesh.log = [](const std::string& line) { std::cerr << line << "\n"; };
      corpus::ImportReport report;
      check(corpus::import_videos_mesh(flags->inputs, flags->out, flags->force, mesh, &report));
      for (const std::string& note : report.notes) std::cerr << "  " << note << "\n";
      std::cerr << "wrote " << flags->out << ": " << report.utterances << " utterances, " << report.frames << " frames, "
                << report.missing << " missing\n";
      return;
    }
    flags->track.resolve();
    flags->import.track = flags->track.options;
    if (!flags->track.quiet) flags->import.log = [](const std::string& line) { std::cerr << line << "\n"; };
    corpus::ImportReport report;
    check(tracking::import_videos(flags->inputs, flags->out, flags->force, flags->import, &report));
    for (const std::string& note : report.notes) std::cerr << "  " << note << "\n";
    std::cerr << "wrote " << flags->out << ": " << report.utterances << " utterances, " << report.frames << " frames, "
              << report.missing << " missing\n";
  });
}

}  // namespace avhmm::cli
