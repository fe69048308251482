// `avhmm corpus import session DIR|NAME-session.zip -o CORPUS`: a take the page's "Train on
// my voice" panel saved ("Save recording", web/train/session.js; the format is specified in
// docs/session-format.md) → the corpus the page trains on. The numbers go through the same
// core code as on the page (training/take_corpus.h: marks from the face-mesh vertices, 25 fps
// from each sentence's start with NaN over gaps, the quietest frames as the neutral face,
// sentences with too few face frames left out, the held-out split), with the take options
// the page recorded in the session.
#pragma once

#include <string>

#include "avhmm/common/result.h"
#include "avhmm/corpus/importers.h"
#include "avhmm/training/take_corpus.h"

namespace avhmm::corpus {

// One saved take read and checked (every file named in the manifest, its sizes and fields).
struct Session {
  std::string name;     // the model name the page used ("my-voice")
  std::string created;  // ISO time, informative
  Take take;
  TakeOptions options;  // the session's, else the core's defaults
};

// Reads DIR (the zip unpacked) or the zip itself (stored entries, CRC-checked). Fails
// naming the file and field: a missing file, another format or version, sizes that
// disagree with the manifest, frames not numbered 0, 1, … or times not increasing.
Result<Session> read_session(const std::string& path);

// The same from a zip's bytes (`name` starts the messages, as the path would).
Result<Session> read_session_zip(const std::string& bytes, const std::string& name);

struct SessionImportOptions {
  std::string held_out_dir;  // also write the page's held-out sentences (the ones it scores) here
  bool all = false;          // every kept sentence into OUT, no held-out split
  std::string name;          // corpus name (default: the session's)
};

// Writes OUT (and held_out_dir) atomically: the training sentences the page trains on
// (or all kept ones with `all`). Fails when no sentence has a face in enough of its frames,
// or when fewer than two are kept without `all` (nothing left to train on after the split).
Status import_session(const std::string& path, const std::string& out, bool overwrite,
                      const SessionImportOptions& options, ImportReport* report);

}  // namespace avhmm::corpus
