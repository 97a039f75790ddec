// rrpgen's C kernels against Pinocchio, native and code-generated with CppADCodeGen.
//
// One source, two programs (run.py builds and runs both):
//
// - compiled with -DGENERATE -DSELECTED=<bits> (at -O0: it runs once), a generator traces the
//   Pinocchio algorithm of each selected kernel with CppAD over CppAD::cg::CG<double>, optimises the
//   tape, and has CppADCodeGen write its C and compile it (with FLAGS) into FOLDER/cg_f<k>.so, the
//   way Pinocchio's own CodeGenBase makes its code-generated functions;
// - compiled with FLAGS, `bench` loads those libraries, links rrpgen's C for the same robot
//   (functions robot_M, ...), runs Pinocchio's algorithms natively, compares the three at 20 random
//   states and times one call of each (medians of 15 interleaved rounds, each a loop over the
//   states).  It prints one line a kernel:
//
//     kernel <name> <native s> <codegen s> <rrpgen s> <max |codegen - native|> <max |rrpgen - native|>
//
// Arguments of both: MODEL (Pinocchio's model, saveToText), FRAME (the Jacobian's frame), FOLDER,
// CC and FLAGS (how CppADCodeGen compiles), STATES (how many) and KERNELS (to time: comma-separated
// positions of the add() calls in main).  Inputs and outputs are flat arrays, as rrpgen's C takes
// them: the code-generated functions read X = [q; v; a or tau] and write the upper triangle of a
// symmetric result.

#ifdef GENERATE
#include <pinocchio/codegen/cppadcg.hpp>  // first: it turns on Pinocchio's CppADCodeGen scalar support
#else
#include <cppad/cg.hpp>
#endif

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifdef GENERATE
using CGScalar = CppAD::cg::CG<double>;
using ADScalar = CppAD::AD<CGScalar>;
using ADModel = pinocchio::ModelTpl<ADScalar>;
using ADData = pinocchio::DataTpl<ADScalar>;
using ADVector = Eigen::Matrix<ADScalar, Eigen::Dynamic, 1>;
using ADMatrix = Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic>;
using RowAD = Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// A traced function Y = f(X) of the AD model.
using Trace = std::function<void(const ADModel &, ADData &, const ADVector &, ADVector &)>;
#define TRACE(k, ...) traced<k>([&](const auto & m, auto & d, const auto & x, auto & y) { __VA_ARGS__; })
#define NATIVE(...) nullptr
#define READ(...) nullptr
#define RRPGEN(...) nullptr
#else
extern "C" {
#include "robot.h"
}
using Trace = std::function<void()>;
#define TRACE(k, ...) nullptr
#define NATIVE(...) [&](std::size_t s) { __VA_ARGS__; }
#define READ(...) [&](double * out) { __VA_ARGS__; }
#define RRPGEN(...) [&](std::size_t s, double * out) { __VA_ARGS__; }
#endif

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// One code-generated function, loaded from its library.
struct Generated
{
  std::unique_ptr<CppAD::cg::DynamicLib<double>> library;
  std::unique_ptr<CppAD::cg::GenericModel<double>> function;

  void operator()(const double * x, std::size_t nx, double * y, std::size_t ny) const
  {
    function->ForwardZero(CppAD::cg::ArrayView<const double>(x, nx), CppAD::cg::ArrayView<double>(y, ny));
  }
};

#ifdef GENERATE
// The kernels this program generates: bit k for the k-th add() in main (run.py compiles one program
// a kernel, in parallel; a trace that is not selected is never instantiated).
#ifndef SELECTED
#define SELECTED (~0u)
#endif

template<unsigned k, typename F>
Trace traced(F f)
{
  if constexpr (((SELECTED) >> k) & 1u)
    return [f](const ADModel & m, ADData & d, const ADVector & x, ADVector & y) { f(m, d, x, y); };
  else
    return nullptr;
}

// Trace `trace` over nx inputs into ny outputs and compile it as function `name` of FOLDER/cg_<name>.so.
void generate(const Model & model, const std::string & name, Eigen::Index nx, Eigen::Index ny, const Trace & trace,
              const std::string & folder, const std::string & cc, const std::vector<std::string> & flags)
{
  ADModel ad_model = model.cast<ADScalar>();
  ADData ad_data(ad_model);
  ADVector X = ADVector::Zero(nx), Y(ny);
  CppAD::Independent(X);
  trace(ad_model, ad_data, X, Y);
  CppAD::ADFun<CGScalar> fun(X, Y);
  fun.optimize("no_compare_op");
  CppAD::cg::ModelCSourceGen<double> source(fun, name);
  source.setCreateForwardZero(true);
  source.setCreateJacobian(false);
  CppAD::cg::ModelLibraryCSourceGen<double> sources(source);
  CppAD::cg::DynamicModelLibraryProcessor<double> processor(sources, folder + "/cg_" + name);
  CppAD::cg::GccCompiler<double> compiler(cc);
  std::vector<std::string> compile_flags = compiler.getCompileFlags();
  compile_flags.erase(compile_flags.begin());  // CppADCodeGen's -O2: FLAGS say the level
  compile_flags.insert(compile_flags.begin(), flags.begin(), flags.end());
  compiler.setCompileFlags(compile_flags);
  processor.createDynamicLibrary(compiler, false);
}
#else
Generated load(const std::string & folder, const std::string & name)
{
  Generated generated;
  generated.library.reset(new CppAD::cg::LinuxDynamicLib<double>(folder + "/cg_" + name + ".so"));
  generated.function = generated.library->model(name);
  return generated;
}
#endif

// The states: q, v, a (or tau) for each, in separate arrays and packed as X = [q; v; a].
struct States
{
  std::size_t count, n;
  std::vector<double> q, v, a, packed;
  States(std::size_t count, std::size_t n, const Model & model, unsigned seed)
  : count(count), n(n), q(count * n), v(count * n), a(count * n), packed(count * 3 * n)
  {
    std::mt19937 random(seed);
    for (std::size_t s = 0; s < count; ++s)
      for (std::size_t i = 0; i < n; ++i)
      {
        const double low = model.lowerPositionLimit[i], high = model.upperPositionLimit[i];
        const bool bounded = std::isfinite(low) && std::isfinite(high) && high - low < 1e3;
        q[s * n + i] = bounded ? std::uniform_real_distribution<double>(low, high)(random)
                               : std::uniform_real_distribution<double>(-3.0, 3.0)(random);
        v[s * n + i] = std::uniform_real_distribution<double>(-1.0, 1.0)(random);
        a[s * n + i] = std::uniform_real_distribution<double>(-1.0, 1.0)(random);
      }
    for (std::size_t s = 0; s < count; ++s)
      for (std::size_t i = 0; i < n; ++i)
      {
        packed[s * 3 * n + i] = q[s * n + i];
        packed[s * 3 * n + n + i] = v[s * n + i];
        packed[s * 3 * n + 2 * n + i] = a[s * n + i];
      }
  }
  Eigen::Map<const Eigen::VectorXd> Q(std::size_t s) const { return {&q[s * n], (Eigen::Index)n}; }
  Eigen::Map<const Eigen::VectorXd> V(std::size_t s) const { return {&v[s * n], (Eigen::Index)n}; }
  Eigen::Map<const Eigen::VectorXd> A(std::size_t s) const { return {&a[s * n], (Eigen::Index)n}; }
};

using Call = std::function<void(std::size_t)>;

// Seconds per call of each of `calls` over the states: medians of 15 rounds, each round a loop over
// every state of each call in turn (interleaved, so that a change of the machine's speed meets all).
std::vector<double> per_call(const std::vector<Call> & calls, std::size_t count)
{
  using clock = std::chrono::steady_clock;
  const auto loop = [count](const Call & call, std::size_t loops) {
    const auto start = clock::now();
    for (std::size_t l = 0; l < loops; ++l)
      for (std::size_t s = 0; s < count; ++s)
        call(s);
    return std::chrono::duration<double>(clock::now() - start).count();
  };
  std::vector<std::size_t> loops(calls.size(), 1);  // loops over the states that take at least 20 ms
  for (std::size_t c = 0; c < calls.size(); ++c)
    while (loop(calls[c], loops[c]) < 0.02 && loops[c] < (1u << 20))
      loops[c] *= 2;
  std::vector<std::vector<double>> rounds(calls.size());
  for (int r = 0; r < 15; ++r)
    for (std::size_t c = 0; c < calls.size(); ++c)
      rounds[c].push_back(loop(calls[c], loops[c]) / double(loops[c] * count));
  std::vector<double> medians;
  for (auto & times : rounds)
  {
    std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
    medians.push_back(times[times.size() / 2]);
  }
  return medians;
}

// One kernel.  native(s) runs Pinocchio's algorithm on state s, its results left where native_read
// finds them; the code-generated function writes `outputs` values (the upper triangle of a symmetric
// result, where `triangle`); rrpgen(s, out) writes rrpgen's result.  Compared as full row-major arrays.
struct Kernel
{
  std::string name;
  int inputs;
  Eigen::Index outputs;
  bool triangle;
  Generated generated;
  std::function<void(std::size_t)> native;
  std::function<void(double *)> native_read;
  std::function<void(std::size_t, double *)> rrpgen;
};

template<typename Matrix>
void flat(const Eigen::MatrixBase<Matrix> & matrix, double * out)  // row-major
{
  Eigen::Map<RowMatrix>(out, matrix.rows(), matrix.cols()) = matrix;
}

void from_upper(const double * upper, Eigen::Index n, double * out)
{
  for (Eigen::Index i = 0, k = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j, ++k)
      out[i * n + j] = out[j * n + i] = upper[k];
}

template<typename Matrix>
void upper_to_full(const Eigen::MatrixBase<Matrix> & matrix, double * out)
{
  const Eigen::Index n = matrix.rows();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i; j < n; ++j)
      out[i * n + j] = out[j * n + i] = matrix(i, j);
}

int main(int argc, char ** argv)
{
  if (argc != 8)
  {
    std::fprintf(stderr, "usage: %s MODEL FRAME FOLDER CC FLAGS STATES KERNELS\n", argv[0]);
    return 2;
  }
  const std::string model_file = argv[1], frame = argv[2], folder = argv[3], cc = argv[4];
  std::vector<std::string> flags;
  std::istringstream words(argv[5]);
  for (std::string flag; words >> flag;)
    flags.push_back(flag);
  const std::size_t count = std::stoul(argv[6]);
  const std::string selected = "," + std::string(argv[7]) + ",";

  Model model;
  model.loadFromText(model_file);
  const Eigen::Index n = model.nv;
  if (model.nq != n || !model.existFrame(frame))
  {
    std::fprintf(stderr, "the model has nq = %d, nv = %d%s\n", int(model.nq), int(n),
                 model.existFrame(frame) ? "" : ", and no such frame");
    return 1;
  }
#ifndef GENERATE
  if (n != ROBOT_N)
  {
    std::fprintf(stderr, "Pinocchio's model has %d joints, rrpgen's %d\n", int(n), ROBOT_N);
    return 1;
  }
#endif
  const pinocchio::FrameIndex frame_id = model.getFrameId(frame);
  Data data(model);
  const States states(count, n, model, 7);
  const auto q = [&](std::size_t s) { return &states.q[s * n]; };
  const auto v = [&](std::size_t s) { return &states.v[s * n]; };
  const auto a = [&](std::size_t s) { return &states.a[s * n]; };
  const auto Q = [&](std::size_t s) { return states.Q(s); };
  const auto V = [&](std::size_t s) { return states.V(s); };
  const auto A = [&](std::size_t s) { return states.A(s); };
  const auto upper = [n](const auto & matrix, auto & y) {
    for (Eigen::Index i = 0, k = 0; i < n; ++i)
      for (Eigen::Index j = i; j < n; ++j)
        y[k++] = matrix(i, j);
  };
  const Eigen::Index triangle = n * (n + 1) / 2;
  Eigen::MatrixXd dq = Eigen::MatrixXd::Zero(n, n), dv = dq, dx = dq, J = Eigen::MatrixXd::Zero(6, n);
  (void)q, (void)v, (void)a, (void)Q, (void)V, (void)A, (void)upper, (void)frame_id;

  std::vector<Kernel> kernels;
  unsigned position = 0;
  const auto add = [&](const std::string & name, int inputs, Eigen::Index outputs, const Trace & trace,
                       std::function<void(std::size_t)> native, std::function<void(double *)> native_read,
                       std::function<void(std::size_t, double *)> rrpgen) {
    const std::string function = "f" + std::to_string(position++);
#ifdef GENERATE
    if (!trace)
      return;
    generate(model, function, inputs * n, outputs, trace, folder, cc, flags);
    kernels.push_back({name, inputs, outputs, outputs == triangle, {}, native, native_read, rrpgen});
#else
    (void)trace;
    if (selected.find("," + std::to_string(position - 1) + ",") == std::string::npos)
      return;
    kernels.push_back({name, inputs, outputs, outputs == triangle, load(folder, function), native, native_read, rrpgen});
#endif
  };

  add("M", 1, triangle,
      TRACE(0, upper(pinocchio::crba(m, d, x.head(n)), y)),
      NATIVE(pinocchio::crba(model, data, Q(s))),
      READ(upper_to_full(data.M, out)),
      RRPGEN(robot_M(q(s), out)));
  add("C", 2, n * n,
      TRACE(1, Eigen::Map<RowAD>(y.data(), n, n) = pinocchio::computeCoriolisMatrix(m, d, x.head(n), x.segment(n, n))),
      NATIVE(pinocchio::computeCoriolisMatrix(model, data, Q(s), V(s))),
      READ(flat(data.C, out)),
      RRPGEN(robot_C(q(s), v(s), out)));
  add("g", 1, n,
      TRACE(2, y = pinocchio::computeGeneralizedGravity(m, d, x.head(n))),
      NATIVE(pinocchio::computeGeneralizedGravity(model, data, Q(s))),
      READ(flat(data.g, out)),
      RRPGEN(robot_g(q(s), out)));
  add("inverse dynamics", 3, n,
      TRACE(3, y = pinocchio::rnea(m, d, x.head(n), x.segment(n, n), x.segment(2 * n, n))),
      NATIVE(pinocchio::rnea(model, data, Q(s), V(s), A(s))),
      READ(flat(data.tau, out)),
      RRPGEN(robot_inverse_dynamics(q(s), v(s), a(s), out)));
  add("forward dynamics", 3, n,
      TRACE(4, y = pinocchio::aba(m, d, x.head(n), x.segment(n, n), x.segment(2 * n, n))),
      NATIVE(pinocchio::aba(model, data, Q(s), V(s), A(s))),
      READ(flat(data.ddq, out)),
      RRPGEN(robot_forward_dynamics(q(s), v(s), a(s), out)));
  add("M⁻¹", 1, triangle,
      TRACE(5, upper(pinocchio::computeMinverse(m, d, x.head(n)), y)),
      NATIVE(pinocchio::computeMinverse(model, data, Q(s))),
      READ(upper_to_full(data.Minv, out)),
      RRPGEN(robot_mass_matrix_inverse(q(s), out)));
  add("∂τ/∂q, ∂τ/∂q̇", 3, 2 * n * n,
      TRACE(6, ADMatrix tq = ADMatrix::Zero(n, n), tv = tq, ta = tq;
            pinocchio::computeRNEADerivatives(m, d, x.head(n), x.segment(n, n), x.segment(2 * n, n), tq, tv, ta);
            Eigen::Map<RowAD>(y.data(), n, n) = tq; Eigen::Map<RowAD>(y.data() + n * n, n, n) = tv),
      NATIVE(pinocchio::computeRNEADerivatives(model, data, Q(s), V(s), A(s), dq, dv, dx)),
      READ(flat(dq, out); flat(dv, out + n * n)),
      RRPGEN(robot_inverse_dynamics_derivatives(q(s), v(s), a(s), out)));
  add("∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ", 3, 3 * n * n,
      TRACE(7, ADMatrix tq = ADMatrix::Zero(n, n), tv = tq, tt = tq;
            pinocchio::computeABADerivatives(m, d, x.head(n), x.segment(n, n), x.segment(2 * n, n), tq, tv, tt);
            tt.template triangularView<Eigen::StrictlyLower>() = tt.transpose();
            Eigen::Map<RowAD>(y.data(), n, n) = tq; Eigen::Map<RowAD>(y.data() + n * n, n, n) = tv;
            Eigen::Map<RowAD>(y.data() + 2 * n * n, n, n) = tt),
      NATIVE(pinocchio::computeABADerivatives(model, data, Q(s), V(s), A(s), dq, dv, dx)),
      READ(dx.triangularView<Eigen::StrictlyLower>() = dx.transpose();
           flat(dq, out); flat(dv, out + n * n); flat(dx, out + 2 * n * n)),
      RRPGEN(robot_forward_dynamics_derivatives(q(s), v(s), a(s), out)));
  add("frame Jacobian", 1, 6 * n,
      TRACE(8, ADMatrix tJ = ADMatrix::Zero(6, n);
            pinocchio::computeFrameJacobian(m, d, x.head(n), frame_id, pinocchio::LOCAL_WORLD_ALIGNED, tJ);
            Eigen::Map<RowAD>(y.data(), 6, n) = tJ),
      NATIVE(pinocchio::computeFrameJacobian(model, data, Q(s), frame_id, pinocchio::LOCAL_WORLD_ALIGNED, J)),
      READ(flat(J, out)),
      RRPGEN(robot_jacobian(q(s), out)));

#ifndef GENERATE
  const auto X = [&](std::size_t s) { return &states.packed[s * 3 * n]; };
  const Eigen::Index largest = 3 * n * n + 6 * n;
  std::vector<double> expected(largest), got(largest), y(largest), sink(largest);
  for (const Kernel & kernel : kernels)
  {
    const Eigen::Index size = kernel.triangle ? n * n : kernel.outputs;
    const std::size_t nx = std::size_t(kernel.inputs * n);
    double codegen_error = 0, rrpgen_error = 0;
    for (std::size_t s = 0; s < std::min<std::size_t>(count, 20); ++s)
    {
      kernel.native(s);
      kernel.native_read(expected.data());
      kernel.generated(X(s), nx, y.data(), kernel.outputs);
      if (kernel.triangle)
        from_upper(y.data(), n, got.data());
      else
        std::copy(y.begin(), y.begin() + size, got.begin());
      for (Eigen::Index k = 0; k < size; ++k)
        codegen_error = std::max(codegen_error, std::abs(got[k] - expected[k]));
      kernel.rrpgen(s, got.data());
      for (Eigen::Index k = 0; k < size; ++k)
        rrpgen_error = std::max(rrpgen_error, std::abs(got[k] - expected[k]));
    }
    const std::vector<double> times = per_call(
      {kernel.native, [&](std::size_t s) { kernel.generated(X(s), nx, sink.data(), kernel.outputs); },
       [&](std::size_t s) { kernel.rrpgen(s, sink.data()); }},
      count);
    std::printf("kernel\t%s\t%.6g\t%.6g\t%.6g\t%.3g\t%.3g\n", kernel.name.c_str(), times[0], times[1], times[2],
                codegen_error, rrpgen_error);
    std::fflush(stdout);
  }
#endif
  return 0;
}
