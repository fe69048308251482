// Head-motion normalisation: each frame's marks are mapped by the similarity (or rigid, or
// translation) transform that best aligns its reference marks — marks that do not move
// with speech, e.g. the nose points — onto fixed reference positions (Umeyama 1991,
// "Least-squares estimation of transformation parameters between two point patterns").
//
// Faces are rows f = [x_1..x_P, y_1..y_P(, z_1..z_P)] (coordinate-major, as in the paper),
// so a block of T frames is [T, P*dim]. Rows with any NaN are missing frames: they stay NaN.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"

namespace avhmm {

enum class HeadMotion {
  kNone,         // frames are used as they are
  kTranslation,  // remove a shift (needs ≥ 1 reference mark)
  kRigid,        // remove a rotation + shift (≥ 2 marks in 2-D, ≥ 3 non-collinear in 3-D)
  kSimilarity,   // remove a rotation + shift + uniform scale (same counts as kRigid)
};

// "none" | "translation" | "rigid" | "similarity": the spelling the model, basis and corpus
// files and the wasm layouts all use.
const char* head_motion_name(HeadMotion motion);

// How frames are brought into the common head frame. Part of a VisualBasis: the same
// reference must be used to build the basis and to fit new frames to it.
struct HeadReference {
  HeadMotion motion = HeadMotion::kNone;
  std::vector<int> marks;     // indices (into the P marks) of the reference marks [R]
  Eigen::MatrixXd positions;  // where those marks sit in the normalised frame [R, dim]
};

// x' = scale · rotation · x + translation, for column vectors x [dim].
struct SimilarityTransform {
  double scale = 1.0;
  Eigen::MatrixXd rotation;     // [dim, dim], orthonormal with det +1
  Eigen::VectorXd translation;  // [dim]
};

// The transform of the kind `motion` that maps `source` onto `target` in least squares
// (both [R, dim], all finite). Fails on too few or degenerate (coincident) points.
Result<SimilarityTransform> align_points(const Eigen::Ref<const Eigen::MatrixXd>& source,
                                         const Eigen::Ref<const Eigen::MatrixXd>& target, HeadMotion motion);

// The R reference marks of one face row f [P*dim] as points [R, dim].
Eigen::MatrixXd reference_points(const HeadReference& reference, const Eigen::Ref<const Eigen::RowVectorXd>& face,
                                 int mark_dim);

// A reference whose positions are the mean of the reference marks over the finite rows of
// `faces` [T, P*dim]. Fails on no finite rows, a mark index out of range or too few marks
// for `motion`.
Result<HeadReference> make_head_reference(const Eigen::Ref<const Eigen::MatrixXd>& faces, int mark_dim,
                                          std::vector<int> marks, HeadMotion motion);

// Maps every row of `faces` [T, P*dim] into the reference frame; NaN rows stay NaN.
// motion kNone returns the input unchanged.
Result<Eigen::MatrixXd> normalize_head(const HeadReference& reference, int mark_dim,
                                       const Eigen::Ref<const Eigen::MatrixXd>& faces);

}  // namespace avhmm
