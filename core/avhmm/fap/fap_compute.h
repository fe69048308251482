// Marks ↔ FAPs. A FAP value is the displacement of its feature point from the neutral
// face along the FAP's axis and sign, in FAPU (ISO/IEC 14496-2 Annex C):
//   v = sign · (p_t − p_0)[axis] / FAPU                                          (1)
// Jaw-relative FAPs (lower lip 5, 10, 11, 16, 52, 57, 58 and chin boss 18, flagged in
// fap_table.h) subtract the jaw's own displacement (that of the chin, FP 2.1, along the
// same axis) when 2.1 is mapped, because players move the lower lip with the jaw first and
// then apply the lip FAPs on top; otherwise they are absolute.
//
// Marks are in the same (head-normalised) frame as the mapping's neutral face. Marks not
// mapped to a feature point, and axes no FAP covers, are not represented by FAPs:
// apply_faps leaves them at the neutral face.
#pragma once

#include <string>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/fap/fap_mapping.h"
#include "avhmm/fap/fap_stream.h"
#include "avhmm/fap/fap_values.h"

namespace avhmm {

// FAP values (1) of every FAP in mapping.faps for one face vector `marks` [P·dim].
// Fails on a wrong length or a non-finite coordinate of a mapped mark (a missing frame).
Result<FapValues> compute_faps(const FapMapping& mapping, const Eigen::Ref<const Eigen::VectorXd>& marks);

// The inverse: the neutral face with each present FAP's displacement added back,
// [P·dim] in corpus axes. FAPs the mapping does not define are ignored.
Eigen::VectorXd apply_faps(const FapMapping& mapping, const FapValues& faps, const Eigen::Ref<const Eigen::VectorXd>& neutral_face);

struct FapQuantizeOptions {
  // Clamp negative values of unidirectional FAPs (open_jaw, thrust_jaw) to 0: tracking
  // noise makes a closed jaw read slightly "up". Off: such a value is an error.
  bool clamp_unidirectional = true;
  // Clamp values beyond the standard's range. Off: such a value is an error.
  bool clamp_to_range = true;
};

struct FapQuantizeReport {
  int frames = 0;
  int missing_frames = 0;   // frames with a NaN mark: written with an empty mask
  int clamped_values = 0;   // values clamped by the options above
};

// A whole track of faces [T, P·dim] → a .fap stream at `frame_rate_hz`: per frame the FAPs
// of compute_faps, rounded to integers and clamped per `options`. When a jaw FAP is clamped
// (e.g. open_jaw < 0 → 0), the jaw-relative FAPs on its axis are re-measured from the
// clamped jaw, so the lower lip still lands where the marks put it. Rows with a NaN in a
// mapped mark (missing frames) get an empty mask.
Result<FapStream> marks_to_fap_stream(const FapMapping& mapping, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                      double frame_rate_hz, const std::string& name,
                                      const FapQuantizeOptions& options = {}, FapQuantizeReport* report = nullptr);

// The same, formatted as .fap text: the function `avhmm invert --fap` and the page use.
Result<std::string> marks_to_fap_text(const FapMapping& mapping, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                      double frame_rate_hz, const std::string& name,
                                      const FapQuantizeOptions& options = {}, FapQuantizeReport* report = nullptr);

}  // namespace avhmm
