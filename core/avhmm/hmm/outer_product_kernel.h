// The full-covariance statistics of Baum-Welch, Σ_t γ_t x_t x_tᵀ = W Wᵀ with W's columns
// √γ_t x_t (a symmetric rank-n update, BLAS's SYRK), as a kernel with a portable and an
// AVX2+FMA body (and an AVX-512 one with AVX2's bits on the lower triangle) chosen at run time (ProjectionKernel, gaussian_projection.h): the default
// build's Eigen is SSE2-only and must stay one set of flags for every translation unit.
//
// Blocks of 8 rows × 4 columns of the lower triangle (the diagonal blocks also fill a few
// entries above the diagonal, which callers ignore); each entry adds its products over the
// frames in order, t = 0, 1, …, onto its previous value, so the result does not depend on
// how the frames are split into calls. Both bodies do the same operations in that order and
// differ only by FMA's single rounding. Inputs finite; no fast-math.
#pragma once

#include <Eigen/Core>

#include "avhmm/hmm/gaussian_projection.h"

namespace avhmm {

// Rows of the padded operands for dimension D: a multiple of 4, plus 4 (the 8-row blocks
// that start on the diagonal run past D into zero rows).
int outer_product_padded_rows(int dim);

// C += W Wᵀ on the lower triangle (and the diagonal blocks). C [P, P], W [P, n] with P =
// outer_product_padded_rows(D) and W's rows D … P−1 zero; C's padding rows end up 0 + 0.
void add_outer_products(const Eigen::Ref<const Eigen::MatrixXd>& W, Eigen::Ref<Eigen::MatrixXd> C, int dim,
                        ProjectionKernel kernel);

}  // namespace avhmm
