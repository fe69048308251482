// The visual basis of the paper's visual features: P marks around the mouth, the neutral
// face f_0 and K independent deformation components u_k, so that any face is
//   f_t = f_0 + Σ_k o_vt,k u_k = f_0 + U o_vt                       (Terissi & Gómez 2008)
// and the coefficients o_vt of a tracked frame are the least-squares fit of U to
// d_t = f_t − f_0. U comes from the deformations D = [d_1 … d_T] by PCA (K components or a
// variance fraction) followed by symmetric-decorrelation FastICA (logcosh, seeded).
//
// Face vectors are coordinate-major: f = [x_1..x_P, y_1..y_P(, z_1..z_P)], length P·dim;
// a block of T frames is a matrix [T, P·dim] with one frame per row (a marks CSV without
// its frame column). Rows containing NaN are missing frames: skipped when building,
// NaN coefficients when fitting.
//
// Coordinates are in the head frame defined by `head` (normalize_head): callers normalise
// tracked frames with the basis's HeadReference before fitting them.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/common/result.h"
#include "avhmm/visual/fast_ica.h"
#include "avhmm/visual/head_normalization.h"

namespace avhmm {

// Names and dimension of the P marks. Names follow docs/corpus.md (e.g. "lip_corner_right",
// "upper_lip_outer_mid", "chin", "nose_tip"), which also maps them to MPEG-4 feature points.
struct MarkLayout {
  std::vector<std::string> names;  // [P]
  int dim = 2;                     // 2 (x, y) or 3 (x, y, z)

  int num_marks() const { return static_cast<int>(names.size()); }
  int face_size() const { return num_marks() * dim; }  // P·dim
  // Position of coordinate `axis` (0 = x, 1 = y, 2 = z) of mark `mark` in a face vector.
  int column(int mark, int axis) const { return axis * num_marks() + mark; }
  // Index of the mark called `name`, or -1.
  int find(const std::string& name) const;
};

struct VisualBasis {
  MarkLayout marks;
  HeadReference head;          // how frames are normalised before f_0 and U apply
  Eigen::VectorXd neutral;     // f_0 [P·dim]
  Eigen::MatrixXd components;  // U [P·dim, K]; column k is u_k

  int num_components() const { return static_cast<int>(components.cols()); }  // K
};

struct VisualBasisOptions {
  // K. 0 means "the smallest K whose PCA explains at least variance_fraction".
  int num_components = 2;
  double variance_fraction = 0.95;
  // seed, iterations, tolerance. Tighter than scikit-learn's 1e-4 / 200: symmetric FastICA
  // creeps along weakly non-Gaussian directions, and on real marks (GRID, K = 6) a 1e-4
  // stop leaves components that differ between seeds (|corr| down to 0.64), while at 1e-8
  // every seed reaches the same fixed point. A basis is built once, so the cost is moot.
  FastIcaOptions ica = [] {
    FastIcaOptions o;
    o.max_iterations = 2000;
    o.tolerance = 1e-8;
    return o;
  }();
};

// What building measured: for the CLI to print and for tests.
struct VisualBasisReport {
  int frames_used = 0;       // finite rows of the deformations
  int frames_skipped = 0;    // rows with a NaN (missing frames)
  Eigen::VectorXd explained_variance_ratio;  // [K], PCA variance fraction per component
  int ica_iterations = 0;
  bool ica_converged = false;
  double ica_final_change = 0;
};

// Builds U from deformations [T, P·dim] (rows d_t = f_t − f_0, each frame's f_0 being the
// neutral face its caller chose, e.g. one per utterance; NaN rows are skipped) and stores
// `marks`, `head` and `neutral` with it. Each u_k is mixing column k of PCA→FastICA, so the
// sources have unit variance over the training frames. Components are ordered by
// decreasing norm ‖u_k‖ and signed so that the largest-magnitude entry of u_k is
// positive, which makes the result deterministic for a seed. Fails (naming the problem) on
// shapes that disagree with `marks`, fewer than K + 2 finite frames, or K out of range.
Result<VisualBasis> build_visual_basis(MarkLayout marks, HeadReference head, Eigen::VectorXd neutral,
                                       const Eigen::Ref<const Eigen::MatrixXd>& deformations,
                                       const VisualBasisOptions& options = {},
                                       VisualBasisReport* report = nullptr);

// Checks a basis read from a file: dim 2 or 3, non-empty marks, shapes of f_0, U and the
// head reference, finite values, U of full column rank.
Status validate_visual_basis(const VisualBasis& basis);

// Least-squares coefficients o [T, K] of faces [T, P·dim] (already head-normalised):
// o_t = argmin ‖U o − (f_t − neutral)‖². NaN rows give NaN rows. `neutral` [P·dim]
// defaults to the basis's f_0; pass an utterance's own neutral face to use that.
Result<Eigen::MatrixXd> fit_coefficients(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& faces);
Result<Eigen::MatrixXd> fit_coefficients(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& faces,
                                         const Eigen::Ref<const Eigen::VectorXd>& neutral);

// Faces [T, P·dim] = f_0 + o · Uᵀ for coefficients o [T, K] (asserts K matches).
Eigen::MatrixXd reconstruct_faces(const VisualBasis& basis, const Eigen::Ref<const Eigen::MatrixXd>& coefficients);

// The neutral face of one utterance: the mean of the finite rows of faces [T, P·dim]
// among `frames` (e.g. its silent frames, or its first and last frames). Fails when none
// of them is finite or an index is out of range.
Result<Eigen::VectorXd> neutral_face(const Eigen::Ref<const Eigen::MatrixXd>& faces, const std::vector<int>& frames);

}  // namespace avhmm
