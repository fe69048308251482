// Baum-Welch speed on the peers' data (../shared/peers, make_data.sh): seconds per
// iteration from the peers' initial-model JSON, the LL trajectory in hmm_numpy.py's format
// (so that bench_hmm.sh can check agreement), and the accumulation's rate, counted on the
// (frame, component) pairs it accumulates, as a fraction of this machine's Eigen GEMM rate
// measured in the same process. One core: the core is run without a parallel_for.
//
//   avhmm_hmm_bench --init INIT.json --sequences DIR [--iterations 10]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hmm/hmm_peer_support.h"
#include "hmm/hmm_test_data.h"
#include "avhmm/hmm/baum_welch.h"

namespace {

using avhmm::CovarianceType;
using avhmm::GmmHmm;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "avhmm_hmm_bench: %s\n", message.c_str());
  std::exit(1);
}

// Best of several n×n×n products: this build's Eigen GEMM rate (GFLOP/s, 2n³ per product).
double gemm_gflops(int n) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n), b = Eigen::MatrixXd::Random(n, n), c(n, n);
  double best = 1e30;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    c.noalias() = a * b;
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (c(0, 0) == 12345.678) std::puts("");  // keep the product
  return 2.0 * n * n * n / best * 1e-9;
}

}  // namespace

int main(int argc, char** argv) {
  std::string init, dir, kernel_name = "auto";
  int iterations = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--init") init = argv[i + 1];
    else if (a == "--sequences") dir = argv[i + 1];
    else if (a == "--iterations") iterations = std::atoi(argv[i + 1]);
    else if (a == "--kernel") kernel_name = argv[i + 1];
    else fail("unknown option " + a);
  }
  if (init.empty() || dir.empty()) fail("usage: avhmm_hmm_bench --init INIT.json --sequences DIR [--iterations I] [--kernel auto|portable|avx2|avx512]");
  // The peers' formats, read by the same code as the peer-comparison tests.
  const std::optional<GmmHmm> initial = avhmm::test::read_peer_model(init);
  if (!initial) fail("cannot read the peers' initial model " + init);
  GmmHmm model = *initial;
  const auto sequences = avhmm::test::read_peer_sequences(dir);
  if (sequences.empty()) fail("no seq_*.csv in " + dir);
  long T = 0;
  for (const auto& s : sequences) T += s.rows();
  const int N = model.num_states(), M = model.num_mixtures(), D = model.dim(), K = N * M;
  const bool full = model.covariance_type == CovarianceType::kFull;
  std::printf("avhmm: eigen %d.%d.%d simd=%s sequences=%zu frames=%ld D=%d N=%d M=%d cov=%s iters=%d threads=1\n",
              EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse(),
              sequences.size(), T, D, N, M, full ? "full" : "diag", iterations);
  std::fflush(stdout);

  // hmm_numpy.py's M-step (no ridge or floors beyond 1e-10), so the LL trajectories compare.
  avhmm::BaumWelchOptions options = avhmm::test::exact_em_options(iterations);
  for (avhmm::ProjectionKernel k : avhmm::supported_projection_kernels())
    if (kernel_name == avhmm::projection_kernel_name(k)) options.kernel = k;
  if (kernel_name != "auto" && kernel_name != avhmm::projection_kernel_name(options.kernel))
    fail("--kernel " + kernel_name + ": not a kernel this CPU has (portable, avx2, avx512)");
  std::printf("kernel=%s\n", avhmm::projection_kernel_name(options.kernel));
  options.progress = [&](const avhmm::IterationReport& it) {
    std::printf("iter %2d LL=%.6f LL/frame=%.6f time_s=%.4f (E %.4f acc %.4f M %.4f)\n", it.iteration,
                it.log_likelihood, it.log_likelihood / T, it.seconds, it.expectation_seconds,
                it.accumulation_seconds, it.maximization_seconds);
    std::fflush(stdout);
  };
  auto report = avhmm::baum_welch(sequences, options, &model);
  if (!report.ok()) fail(report.message());
  std::printf("final   LL=%.6f LL/frame=%.6f\n", report->final_log_likelihood, report->final_log_likelihood / T);

  double total = 0, acc = 0, e = 0, frames = 0, pruned = 0;
  int uncertified = 0;
  for (const auto& it : report->iterations) {
    total += it.seconds, acc += it.accumulation_seconds, e += it.expectation_seconds;
    frames += it.statistics_frames;
    pruned += it.pruned_densities;
    uncertified += it.uncertified_sequences;
  }
  const double n_it = std::max<size_t>(1, report->iterations.size());
  const double gemm = gemm_gflops(1024);
  // Flops the accumulation does per iteration, over the (frame, component) pairs it
  // accumulates (statistics_frames), not the dense K·T: a figure one core can reach. Full:
  // per pair the lower triangle of √γx (√γx)ᵀ (D(D+1)/2 multiply-adds) and Σ γ x (D);
  // diagonal: per pair γ x and γ x∘x (2D multiply-adds), the K·T·4D of a dense
  // [K, T] × [T, 2D] product only when every pair is kept.
  const double acc_flops = frames / n_it * (full ? double(D) * (D + 1) + 2.0 * D : 4.0 * D);
  const double acc_gflops = acc_flops / (acc / n_it) * 1e-9;
  if (full)
    std::printf("accumulation used %.1f %% of the frame-component pairs (min_posterior %.0e)\n",
                100.0 * frames / n_it / (double(K) * T), options.min_posterior);
  else
    std::printf("accumulation used %.1f %% of the frame-component pairs (those the E-step kept)\n",
                100.0 * frames / n_it / (double(K) * T));
  if (full)
    std::printf("E-step pruned %.1f %% of the frame-component densities (density_beam %g), "
                "%d sequence-iterations not certified and done in full\n",
                100.0 * pruned / n_it / (double(K) * T), options.density_beam, uncertified);
  std::printf("GEMM 1024^3: %.2f GFLOP/s (Eigen, this build, one core)\n", gemm);
  std::printf("accumulation: %.4f s/iter, %.2f GFLOP/s on the pairs accumulated = %.0f %% of GEMM; E-step %.4f s/iter\n",
              acc / n_it, acc_gflops, 100.0 * acc_gflops / gemm, e / n_it);
  std::printf("TIMING peer=avhmm N=%d M=%d cov=%s frames=%ld D=%d iters=%zu total_s=%.3f per_iter_s=%.4f "
              "frames_per_s=%.0f gemm_gflops=%.2f accumulation_gflops=%.2f accumulation_fraction=%.3f\n",
              N, M, full ? "full" : "diag", T, D, report->iterations.size(), total, total / n_it,
              T * n_it / total, gemm, acc_gflops, acc_gflops / gemm);
  return 0;
}
