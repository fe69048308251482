// `avhmm fap`: MPEG-4 FAP streams (.fap) from tracked marks, and what a .fap file holds.
//
//   avhmm fap from-marks MAPPING MARKS.csv -o OUT.fap [--fps R] [--name N] [--neutral-frame I]
//   avhmm fap mapping MARKS.csv -o MAPPING.json [--neutral-frame I] [--axes image|mpeg4|ema]
//   avhmm fap info FILE.fap          summary; values out of range are warnings (exit 0)
//
// MAPPING is one of
//   auto         feature points recognised from the mark names (known_feature_points),
//                neutral face = frame --neutral-frame of MARKS.csv, marks used as they are;
//   CORPUS_DIR   a corpus folder (docs/corpus.md): corpus.json's feature points, its head
//                normalisation (reference marks, motion) applied to the track, and its
//                neutral frames when MARKS.csv is one of its utterances;
//   MAPPING.json a mapping file written by `avhmm fap mapping`, or a model file with a
//                "fap_mapping" section (the marks must then be in the model's head frame).
// MARKS.csv has columns NAME_x, NAME_y(, NAME_z) per mark (other columns such as t_s or
// frame are ignored; leading '#' lines are comments), e.g. a corpus's ID.marks.csv
// (docs/corpus.md). Axes (--axes): 2-D marks default to image axes
// (x right, y down), 3-D to the EMA importer's (x anterior, y left, z up).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>

#include "avhmm/corpus/corpus.h"
#include "avhmm/fap/fap_compute.h"
#include "avhmm/fap/fap_mapping_json.h"
#include "avhmm/io/atomic_file.h"
#include "avhmm/io/csv_table.h"
#include "commands.h"

namespace avhmm::cli {
namespace {

struct MarksTrack {
  std::vector<std::string> names;
  int dim = 2;
  Eigen::MatrixXd faces;  // [T, P·dim], coordinate-major
  double frame_rate_hz = 0;  // from a t_s column, 0 when there is none
};

Result<MarksTrack> read_marks_track(const std::string& path) {
  Result<std::string> text = io::read_file(path);
  if (!text.ok()) return text.status();
  size_t start = 0;
  while (start < text->size() && (*text)[start] == '#') {
    const size_t end = text->find('\n', start);
    start = end == std::string::npos ? text->size() : end + 1;
  }
  Result<io::CsvTable> table = io::parse_csv(text->substr(start), path);
  if (!table.ok()) return table.status();
  MarksTrack track;
  std::map<std::string, std::array<int, 3>> columns;
  int time_column = -1;
  for (size_t c = 0; c < table->header.size(); ++c) {
    const std::string& h = table->header[c];
    if (h == "t_s") time_column = static_cast<int>(c);
    if (h.size() < 3 || h[h.size() - 2] != '_') continue;
    const int axis = h.back() == 'x' ? 0 : h.back() == 'y' ? 1 : h.back() == 'z' ? 2 : -1;
    if (axis < 0) continue;
    const std::string name = h.substr(0, h.size() - 2);
    if (!columns.count(name)) {
      columns[name] = {-1, -1, -1};
      if (axis == 0) track.names.push_back(name);
    }
    columns[name][axis] = static_cast<int>(c);
  }
  if (track.names.empty()) return Status::Error(path + ": no NAME_x/NAME_y mark columns in the header");
  track.dim = columns[track.names[0]][2] >= 0 ? 3 : 2;
  for (const std::string& name : track.names) {
    for (int a = 0; a < track.dim; ++a) {
      if (columns[name][a] < 0) {
        return Status::Error(path + ": mark " + name + " has no " + std::string(1, "xyz"[a]) + " column (every mark needs " +
                             (track.dim == 3 ? "x, y and z" : "x and y") + ")");
      }
    }
  }
  const int P = static_cast<int>(track.names.size());
  track.faces.resize(table->values.rows(), P * track.dim);
  for (int m = 0; m < P; ++m) {
    for (int a = 0; a < track.dim; ++a) track.faces.col(a * P + m) = table->values.col(columns[track.names[m]][a]);
  }
  if (time_column >= 0 && table->values.rows() >= 2) {
    const double dt = table->values(1, time_column) - table->values(0, time_column);
    if (dt > 0) track.frame_rate_hz = std::round(1.0 / dt * 1000) / 1000;
  }
  return track;
}

AxisMap parse_axes(const std::string& name, int dim) {
  if (name == "image") return AxisMap::image();
  if (name == "mpeg4") return AxisMap::mpeg4(dim);
  if (name == "ema") return AxisMap::haskins_ema();
  throw CommandFailure{"--axes must be image, mpeg4 or ema, got \"" + name + "\""};
}

// A mapping built from the track's own mark names and one of its frames.
FapMapping auto_mapping(const MarksTrack& track, int neutral_frame, const std::string& axes_name) {
  if (neutral_frame < 0 || neutral_frame >= track.faces.rows()) {
    throw CommandFailure{"--neutral-frame " + std::to_string(neutral_frame) + " is outside the " +
                         std::to_string(track.faces.rows()) + " frames of the marks"};
  }
  const std::string axes = axes_name.empty() ? (track.dim == 2 ? "image" : "ema") : axes_name;
  const auto pairs = known_feature_points(track.names);
  if (pairs.empty()) {
    std::string names;
    for (const std::string& n : track.names) names += (names.empty() ? "" : ", ") + n;
    throw CommandFailure{"no mark name is a known lip feature point (marks: " + names +
                         "); write a mapping file (see `avhmm fap mapping --help`)"};
  }
  return check(make_fap_mapping(track.names, track.dim, parse_axes(axes, track.dim), pairs,
                                track.faces.row(neutral_frame).transpose()));
}

// A corpus folder's feature points; normalises `track` with the corpus's head reference.
FapMapping corpus_mapping(const std::string& dir, const std::string& marks_path, MarksTrack& track, int neutral_frame,
                          const std::string& axes_name) {
  const corpus::CorpusInfo info = check(corpus::read_corpus_info(dir));
  if (info.marks.names != track.names || info.marks.dim != track.dim) {
    throw CommandFailure{marks_path + " does not have the marks of corpus " + dir + " (" +
                         std::to_string(info.marks.num_marks()) + " " + std::to_string(info.marks.dim) + "-D marks)"};
  }
  if (info.feature_points.empty()) throw CommandFailure{"corpus " + dir + " names no MPEG-4 feature points"};
  if (info.head_motion != HeadMotion::kNone && !info.reference_marks.empty()) {
    std::vector<int> references;
    for (const std::string& name : info.reference_marks) {
      for (int m = 0; m < info.marks.num_marks(); ++m)
        if (info.marks.names[m] == name) references.push_back(m);
    }
    const HeadReference head = check(make_head_reference(track.faces, track.dim, references, info.head_motion));
    track.faces = check(normalize_head(head, track.dim, track.faces));
  }
  std::vector<int> frames = {neutral_frame};
  std::string stem = std::filesystem::path(marks_path).filename().string();
  if (stem.size() > 10 && stem.substr(stem.size() - 10) == ".marks.csv") stem.resize(stem.size() - 10);
  const int utterance = info.find_utterance(stem);
  if (utterance >= 0) frames = check(corpus::neutral_frames_of(info, utterance, static_cast<int>(track.faces.rows())));
  if (frames.empty()) frames = {neutral_frame};
  const Eigen::VectorXd neutral = check(neutral_face(track.faces, frames));
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const auto& [mark, fp] : info.feature_points) pairs.emplace_back(fp, mark);
  if (track.frame_rate_hz <= 0) track.frame_rate_hz = info.frame_rate_hz;
  const std::string axes = axes_name.empty() ? (track.dim == 2 ? "image" : "ema") : axes_name;
  return check(make_fap_mapping(track.names, track.dim, parse_axes(axes, track.dim), pairs, neutral));
}

// A mapping file, or the "fap_mapping" section of a model file.
FapMapping read_mapping_file(const std::string& path) {
  const std::string text = check(io::read_file(path));
  const nlohmann::json json = nlohmann::json::parse(text, nullptr, false);
  if (json.is_discarded()) throw CommandFailure{path + " is not valid JSON"};
  if (json.is_object() && json.contains("fap_mapping")) return check(fap_mapping_from_json(json["fap_mapping"], "fap_mapping"));
  if (json.is_object() && (json.contains("hmm") || json.contains("format_version"))) {
    throw CommandFailure{"model " + path + " has no FAP mapping (its corpus names no MPEG-4 lip feature points); "
                         "use MAPPING = auto or a mapping file from `avhmm fap mapping`"};
  }
  return check(fap_mapping_from_json(json, path));
}

void print_mapping(const FapMapping& mapping) {
  std::cerr << "fap: " << mapping.points.size() << " feature points:";
  for (const FeaturePointMark& p : mapping.points) std::cerr << " " << p.feature_point << "=" << p.mark;
  std::cerr << "\nfap: MW0 " << mapping.fapu.mw0 << " (" << fapu_source_name(mapping.fapu.mw0_source) << "), MNS0 "
            << mapping.fapu.mns0 << " (" << fapu_source_name(mapping.fapu.mns0_source) << "); " << mapping.faps.size()
            << " FAPs:";
  for (int id : mapping.faps) std::cerr << " " << id;
  std::cerr << "\n";
}

void add_from_marks(CLI::App& fap) {
  struct Options {
    std::string mapping, marks, out, name = "avhmm", axes;
    double fps = 0;
    int neutral_frame = 0;
    bool strict = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = fap.add_subcommand("from-marks", "Write the .fap stream of a marks track");
  command->add_option("mapping", options->mapping, "auto, a corpus folder, a mapping file, or a model file with a FAP mapping")->required();
  command->add_option("marks", options->marks, "marks CSV (NAME_x, NAME_y[, NAME_z] columns)")->required();
  command->add_option("-o,--output", options->out, "output .fap file")->required();
  command->add_option("--fps", options->fps, "frame rate (default: from the t_s column)");
  command->add_option("--name", options->name, "stream name in the .fap header (one word)");
  command->add_option("--neutral-frame", options->neutral_frame, "auto/corpus mapping: the neutral frame (default 0)");
  command->add_option("--axes", options->axes, "auto/corpus mapping: image (2-D default), ema (3-D default) or mpeg4");
  command->add_flag("--strict", options->strict, "fail on values beyond the standard's range instead of clamping");
  command->callback([options] {
    MarksTrack track = check(read_marks_track(options->marks));
    const FapMapping mapping =
        options->mapping == "auto" ? auto_mapping(track, options->neutral_frame, options->axes)
        : std::filesystem::is_directory(options->mapping)
            ? corpus_mapping(options->mapping, options->marks, track, options->neutral_frame, options->axes)
            : read_mapping_file(options->mapping);
    if (mapping.mark_names != track.names || mapping.dim != track.dim) {
      throw CommandFailure{options->marks + " has " + std::to_string(track.names.size()) + " " + std::to_string(track.dim) +
                           "-D marks, the mapping expects " + std::to_string(mapping.mark_names.size()) + " " +
                           std::to_string(mapping.dim) + "-D marks with the same names"};
    }
    const double fps = options->fps > 0 ? options->fps : track.frame_rate_hz;
    if (!(fps > 0)) throw CommandFailure{options->marks + " has no t_s column: give --fps"};
    print_mapping(mapping);
    FapQuantizeOptions quantize;
    quantize.clamp_to_range = quantize.clamp_unidirectional = !options->strict;
    FapQuantizeReport report;
    const std::string text = check(marks_to_fap_text(mapping, track.faces, fps, options->name, quantize, &report));
    check(io::write_file_atomic(options->out, text));
    std::cerr << "fap: wrote " << options->out << ": " << report.frames << " frames at " << fps << " fps, "
              << report.missing_frames << " missing, " << report.clamped_values << " values clamped\n";
  });
}

void add_mapping(CLI::App& fap) {
  struct Options {
    std::string marks, out, axes, corpus;
    int neutral_frame = 0;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = fap.add_subcommand("mapping", "Write the FAP mapping recognised from a marks track's names");
  command->add_option("marks", options->marks, "marks CSV")->required();
  command->add_option("-o,--output", options->out, "output mapping .json")->required();
  command->add_option("--corpus", options->corpus, "take feature points, head normalisation and neutral from this corpus");
  command->add_option("--neutral-frame", options->neutral_frame, "the neutral frame (default 0)");
  command->add_option("--axes", options->axes, "image (2-D default), ema (3-D default) or mpeg4");
  command->callback([options] {
    MarksTrack track = check(read_marks_track(options->marks));
    const FapMapping mapping = options->corpus.empty()
                                   ? auto_mapping(track, options->neutral_frame, options->axes)
                                   : corpus_mapping(options->corpus, options->marks, track, options->neutral_frame, options->axes);
    print_mapping(mapping);
    check(io::write_file_atomic(options->out, fap_mapping_to_json(mapping).dump(2) + "\n"));
  });
}

// Consecutive frames with the same FAP 1 (viseme) or FAP 2 (expression) entry, one line
// per run: "viseme frames 0-9 select1 3 select2 7 blend 20 def 1".
template <class Entry, class Print>
void print_entry_runs(const FapStream& stream, int id, const char* what, Entry entry, Print print) {
  size_t i = 0;
  while (i < stream.frames.size()) {
    if (!stream.frames[i].present[id - 1]) { ++i; continue; }
    size_t j = i + 1;
    while (j < stream.frames.size() && stream.frames[j].present[id - 1] && entry(stream.frames[j]) == entry(stream.frames[i])) ++j;
    std::cout << what << " frames " << stream.frames[i].number;
    if (j - i > 1) std::cout << "-" << stream.frames[j - 1].number;
    print(entry(stream.frames[i]));
    std::cout << "\n";
    i = j;
  }
}

void add_info(CLI::App& fap) {
  auto path = std::make_shared<std::string>();
  CLI::App* command = fap.add_subcommand("info", "Check a .fap file and summarise it (values out of range are warnings)");
  command->add_option("file", *path, ".fap file")->required();
  command->callback([path] {
    const FapStream stream = check(parse_fap_text(check(io::read_file(*path)), *path));
    for (const FapValueWarning& warning : stream.warnings) std::cerr << "warning: " << describe_fap_warning(warning) << "\n";
    std::cout << "name " << stream.name << "\nframe_rate_hz " << stream.frame_rate_hz << "\nframes " << stream.frames.size()
              << "\nduration_s " << stream.frames.size() / stream.frame_rate_hz << "\nwarnings " << stream.warnings.size() << "\n";
    for (int id = 1; id <= kNumFaps; ++id) {
      int count = 0, lo = 0, hi = 0;
      for (const FapFrame& frame : stream.frames) {
        if (!frame.present[id - 1]) continue;
        const int v = frame.value[id - 1];
        lo = count ? std::min(lo, v) : v;
        hi = count ? std::max(hi, v) : v;
        ++count;
      }
      if (!count) continue;
      const FapInfo* info = find_fap(id);
      const char* name = id == 1 ? "viseme" : id == 2 ? "expression" : info ? info->name : "(not rendered by avhmm)";
      std::cout << "fap " << id << " " << name << " frames " << count;
      if (id > 2) std::cout << " min " << lo << " max " << hi;
      std::cout << "\n";
    }
    print_entry_runs(stream, 1, "viseme", [](const FapFrame& f) { return f.viseme; }, [](const FapViseme& v) {
      std::cout << " select1 " << v.select1 << " select2 " << v.select2 << " blend " << v.blend << " def " << v.def;
    });
    print_entry_runs(stream, 2, "expression", [](const FapFrame& f) { return f.expression; }, [](const FapExpression& e) {
      std::cout << " select1 " << e.select1 << " intensity1 " << e.intensity1 << " select2 " << e.select2 << " intensity2 "
                << e.intensity2 << " init_face " << e.init_face << " def " << e.def;
    });
  });
}

}  // namespace

void add_fap_command(CLI::App& app) {
  CLI::App* fap = app.add_subcommand("fap", "MPEG-4 FAP streams (.fap): write from marks, inspect");
  fap->require_subcommand(1);
  add_from_marks(*fap);
  add_mapping(*fap);
  add_info(*fap);
}

}  // namespace avhmm::cli
