// The corpus layout of faces tracked as iBUG-300W 68-point landmarks (face-api on GRID s1,
// talking_pd) and of faces from the MediaPipe face mesh mapped onto the same points
// (face_mesh_marks.h): 30 marks in 2-D pixels, y down — the 20 lip points, the chin and 9
// nose points, their MPEG-4 feature points, the nose bridge/ridge/tip and nostril wings as
// reference marks with similarity head motion. One table for the CLI's importers
// (`corpus import grid | landmarks68 | video --landmarks mesh`) and the page, so that a
// corpus recorded in the browser has the layout of one imported from GRID.
#pragma once

#include "avhmm/training/training_corpus.h"

namespace avhmm {

// One mark: its iBUG-300W point, its corpus name (left/right are the subject's own: image
// right = subject left) and its MPEG-4 feature point ("" when none corresponds).
struct Ibug68Mark {
  int ibug_index;
  const char* name;
  const char* feature_point;
};

// The 30 marks in corpus order [P = 30].
constexpr int kIbug68MarkCount = 30;
extern const Ibug68Mark kIbug68Marks[kIbug68MarkCount];

// The layout at `frame_rate_hz`: marks in kIbug68Marks' order, dim 2, units "px", the
// feature points, reference marks, HeadMotion::kSimilarity, and the neutral spec of the
// face-mesh importer: NeutralMethod::kUtteranceFrames (each utterance lists its neutral
// frames, neutral_frames_with_face of face_mesh_marks.h). Importers with another neutral
// rule (GRID's aligned silences, first/last frames) overwrite `neutral`.
CorpusLayout ibug68_layout(double frame_rate_hz);

}  // namespace avhmm
