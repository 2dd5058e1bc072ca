// SGPDM objective-and-gradient cost against N (d = 6, D_Y = 20, D_Z = 30), and the SCG
// against L-BFGS comparison on the same training problems.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "gp/lapack.hpp"
#include "gp/objective.hpp"
#include "gp/optimise.hpp"
#include "gp/sgpdm.hpp"
#include "gp/sparse_objective.hpp"

using namespace talkhead::gp;

namespace {

struct Problem {
  Matrix Y, Z;
  std::vector<int> lengths;
};

// Smooth latent trajectories mapped nonlinearly to 20 and 30 dimensions, sequences of 50.
Problem make_problem(int N) {
  std::mt19937 rng(N);
  std::normal_distribution<double> n(0, 1);
  Matrix Ay(20, 3), Az(30, 3);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 3; ++j) Ay(i, j) = n(rng);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 3; ++j) Az(i, j) = n(rng);
  Problem p;
  p.Y.resize(N, 20);
  p.Z.resize(N, 30);
  for (int t = 0; t < N; ++t) {
    double s = 0.15 * t + (t / 50) * 1.7;
    Eigen::Vector3d h(std::cos(s), std::sin(2 * s), 1.0);
    for (int j = 0; j < 20; ++j) p.Y(t, j) = std::tanh(Ay.row(j).dot(h)) + 0.05 * n(rng);
    for (int j = 0; j < 30; ++j) p.Z(t, j) = std::sin(Az.row(j).dot(h)) + 0.05 * n(rng);
  }
  for (int left = N; left > 0; left -= 50) p.lengths.push_back(std::min(50, left));
  p.Y.rowwise() -= p.Y.colwise().mean();
  p.Z.rowwise() -= p.Z.colwise().mean();
  return p;
}

// Training's starting hyperparameters for a D-dimensional space (d = 6).
ObsParams start_params(int D) { return {0, std::log(1.0 / 6), std::log(100.0), Vector::Zero(D)}; }

void BM_SgpdmObjectiveGradient(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  Problem pr = make_problem(N);
  SgpdmObjective obj(pr.Y, pr.Z, SequenceLayout(pr.lengths), 6, DynamicsParams{});
  Vector p = obj.pack(initial_latent(pr.Y, pr.Z, 6, LatentInit::pca), start_params(20), start_params(30)), g;
  for (auto _ : state) benchmark::DoNotOptimize(obj(p, g));
  state.SetComplexityN(N);
}
BENCHMARK(BM_SgpdmObjectiveGradient)->Arg(100)->Arg(250)->Arg(500)->Arg(1000)->Arg(2000)
    ->Unit(benchmark::kMillisecond)->Complexity();

// The sparse objective (150 inducing points) at the sizes of a whole corpus: linear in N.
void BM_SparseSgpdmObjectiveGradient(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0)), M = 150;
  Problem pr = make_problem(N);
  SparseSgpdmObjective obj(pr.Y, pr.Z, SequenceLayout(pr.lengths), 6, M, DynamicsParams{});
  const ObsParams py = start_params(20), pz = start_params(30);
  Matrix X = initial_latent(pr.Y, pr.Z, 6, LatentInit::pca), U(M, 6);
  for (int i = 0; i < M; ++i) U.row(i) = X.row(static_cast<Eigen::Index>(i) * N / M);
  Vector p = obj.pack(X, U, py, pz), g;
  for (auto _ : state) benchmark::DoNotOptimize(obj(p, g));
  state.SetComplexityN(N);
}
BENCHMARK(BM_SparseSgpdmObjectiveGradient)->Arg(1000)->Arg(4000)->Arg(18000)
    ->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

// The ratio: the objective with its gradient against its floor, the three N x N
// factorisations and inverses it needs (audio, visual, dynamics), timed in the same run.
void BM_SgpdmObjectiveOverFloor(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  Problem pr = make_problem(N);
  SgpdmObjective obj(pr.Y, pr.Z, SequenceLayout(pr.lengths), 6, DynamicsParams{});
  Vector p = obj.pack(initial_latent(pr.Y, pr.Z, 6, LatentInit::pca), start_params(20), start_params(30)), g;
  Matrix A = Matrix::Random(N, N);
  Matrix K = A * A.transpose(), inv;
  K.diagonal().array() += N;
  double objective_s = 0, floor_s = 0, logdet, jitter;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(obj(p, g));
    auto t1 = std::chrono::steady_clock::now();
    for (int k = 0; k < 3; ++k) benchmark::DoNotOptimize(inverse_spd(K, inv, &logdet, &jitter));
    auto t2 = std::chrono::steady_clock::now();
    objective_s += std::chrono::duration<double>(t1 - t0).count();
    floor_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["objective_ms"] = 1e3 * objective_s / static_cast<double>(state.iterations());
  state.counters["floor_ms"] = 1e3 * floor_s / static_cast<double>(state.iterations());
  state.counters["ratio"] = objective_s / floor_s;
}
BENCHMARK(BM_SgpdmObjectiveOverFloor)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

// Training a 300-frame model to the optimiser's tolerance; counters give iterations and the
// final objective so the two optimisers can be compared at equal objective.
void BM_SgpdmTrain(benchmark::State& state) {
  Problem pr = make_problem(300);
  SgpdmOptions o;
  o.optimiser = state.range(0) == 0 ? Optimiser::scg : Optimiser::lbfgs;
  o.optimise = {static_cast<int>(state.range(1)), 1e-7, 1e-8};
  TrainReport r;
  for (auto _ : state) Sgpdm::train(pr.Y, pr.Z, pr.lengths, o, "bench", &r);
  state.counters["iterations"] = r.optimiser.iterations;
  state.counters["evaluations"] = r.optimiser.evaluations;
  state.counters["objective"] = r.final_objective;
  state.SetLabel(state.range(0) == 0 ? "scg" : "lbfgs");
}
BENCHMARK(BM_SgpdmTrain)->Args({0, 100})->Args({1, 100})->Args({0, 300})->Args({1, 300})
    ->Unit(benchmark::kSecond)->Iterations(1);


// The floating-point rates docs/performance.md quotes: dgemm (the machine's practical peak through
// OpenBLAS) and the factor + inverse-from-factor of one N x N kernel matrix.
void BM_Dgemm(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Matrix A = Matrix::Random(n, n), B = Matrix::Random(n, n), C(n, n);
  for (auto _ : state) {
    C.noalias() = A * B;
    benchmark::DoNotOptimize(C.data());
  }
  state.counters["GFLOPs"] = benchmark::Counter(2.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate,
                                                benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Dgemm)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_InverseSpd(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Matrix A = Matrix::Random(n, n);
  Matrix K = A * A.transpose();
  K.diagonal().array() += n;
  Matrix inv;
  double logdet, jitter;
  for (auto _ : state) benchmark::DoNotOptimize(inverse_spd(K, inv, &logdet, &jitter));
  // dpotrf n^3/3 + dpotri 2n^3/3
  state.counters["GFLOPs"] = benchmark::Counter(1.0 * n * n * n, benchmark::Counter::kIsIterationInvariantRate,
                                                benchmark::Counter::kIs1000);
}
BENCHMARK(BM_InverseSpd)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
