// fisher_solve: solve (A + d I) x = b, A symmetric from a Matrix Market file (or A = (1/m) JᵀJ
// from a factor file), with any fisherkit solver; writes x as a Matrix Market n × 1 array and an
// optional JSON summary.
//
// Exit status: 0 a solution was found (including a minimum-length least-squares solution);
// 1 the solver stopped without one (iteration cap, not positive definite, singular, nonpositive
// curvature, ...); 2 bad input (options, files, sizes, NaN or Inf in A or b). A message always goes
// to stderr. x is written only when a solution was found; existing files are never truncated on
// failure.

#include "fisherkit/solvers/cg.hpp"
#include "fisherkit/solvers/cholmod_cholesky.hpp"
#include "fisherkit/solvers/dense_cholesky.hpp"
#include "fisherkit/solvers/gauss_jordan.hpp"
#include "fisherkit/solvers/low_rank_factor.hpp"
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/solvers/minres_qlp.hpp"
#include "fisherkit/solvers/symmetric_eigen.hpp"
#include "fisherkit/solvers/versions.hpp"
#include "fisherkit/solvers/woodbury.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>

namespace fs = fisherkit::solvers;
using fs::Matrix;
using fs::Vector;

namespace {

struct Arguments {
  std::string matrix, factor, rhs, x0, out, summary, solver;
  double damping = 0;
  double rtol = 1e-10;
  std::optional<int> maxit;
};

const std::map<std::string, std::string> kSolvers = {
    {"minres-qlp", "MINRES-QLP (Choi, Paige & Saunders)"},
    {"cg", "conjugate gradients"},
    {"cholesky", "dense Cholesky (Eigen LLT)"},
    {"gauss-jordan", "Gauss-Jordan inverse with partial pivoting"},
    {"cholmod", "sparse Cholesky (SuiteSparse CHOLMOD)"},
    {"eigen", "symmetric eigendecomposition (minimum-length solution)"},
    {"woodbury", "exact low-rank solve of (1/m) J^T J + d I (needs --factor)"},
};

bool iterative(const std::string& solver) {
  return solver == "minres-qlp" || solver == "cg";
}

// The system's operator: an explicit symmetric A, or A = (1/m) JᵀJ kept as the factor.
struct System {
  Matrix a;  // empty when only the factor is kept
  Matrix j;  // empty unless --factor
  Eigen::Index size() const { return j.size() > 0 ? j.cols() : a.rows(); }
  Vector apply(const Vector& x) const {
    if (a.size() > 0 || j.size() == 0) return a * x;
    return j.transpose() * (j * x) / static_cast<double>(j.rows());
  }
};

fs::SolveResult run(const Arguments& args, const System& system, const Vector& b) {
  const std::string& s = args.solver;
  if (iterative(s)) {
    const auto op = fs::make_operator(system.size(), [&](fs::ConstVectorRef x, fs::VectorRef y) {
      if (system.a.size() > 0) {
        y.noalias() = system.a * x;
      } else {
        const Vector u = system.j * x / static_cast<double>(system.j.rows());
        y.noalias() = system.j.transpose() * u;
      }
    });
    Vector x0;
    if (!args.x0.empty()) {
      x0 = fs::read_matrix_market_vector(args.x0);
      if (x0.size() != b.size()) {
        throw std::invalid_argument(args.x0 + ": x0 has size " + std::to_string(x0.size()) +
                                    ", expected " + std::to_string(b.size()));
      }
    }
    if (s == "minres-qlp") {
      fs::MinresQlpOptions o;
      o.damping = args.damping;
      o.rtol = args.rtol;
      o.maxit = args.maxit;
      o.x0 = x0;
      return fs::minres_qlp(op, b, o);
    }
    fs::CgOptions o;
    o.damping = args.damping;
    o.rtol = args.rtol;
    o.maxit = args.maxit;
    o.x0 = x0;
    return fs::cg(op, b, o);
  }
  if (s == "woodbury") {
    const fs::DenseFactor factor(system.j);
    fs::WoodburyOptions o;
    o.refinement_steps = 1;
    return fs::woodbury_solve(factor, b, args.damping, o);
  }
  if (s == "cholmod") {
    auto chol = system.j.size() > 0 ? fs::CholmodCholesky::from_factor(system.j)
                                    : fs::CholmodCholesky::from_symmetric(system.a);
    return chol.solve(b, args.damping);
  }
  const Matrix& a = system.a;
  if (s == "cholesky") return fs::dense_cholesky(a, b, args.damping);
  if (s == "gauss-jordan") return fs::gauss_jordan_solve(a, b, args.damping);
  return fs::eigen_solve(a, b, args.damping);
}

int exit_code(fs::Status status) {
  if (fs::found_solution(status)) return 0;
  if (status == fs::Status::non_finite) return 2;
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fisher_solve: solve (A + d I) x = b from Matrix Market files"};
  Arguments args;
  std::string solver_help = "the solver:";
  for (const auto& [name, what] : kSolvers) solver_help += "\n  " + name + ": " + what;
  app.add_option("--solver", args.solver, solver_help)->required()->check(CLI::IsMember([] {
    std::vector<std::string> names;
    for (const auto& [name, what] : kSolvers) names.push_back(name);
    return names;
  }()));
  app.add_option("--matrix", args.matrix,
                 "symmetric A (Matrix Market array or coordinate, lower triangle stored)");
  app.add_option("--factor", args.factor, "J (m x p, Matrix Market): A = (1/m) J^T J");
  app.add_option("--rhs", args.rhs, "b (Matrix Market n x 1 array)")->required();
  app.add_option("--damping", args.damping, "d >= 0 in (A + d I) (woodbury: d > 0)")
      ->default_val(0.0);
  app.add_option("--rtol", args.rtol, "relative tolerance of minres-qlp and cg")
      ->default_val(1e-10)
      ->check(CLI::PositiveNumber);
  app.add_option("--maxit", args.maxit, "iteration cap of minres-qlp and cg (default 4n / 2n)")
      ->check(CLI::PositiveNumber);
  app.add_option("--x0", args.x0, "warm start for minres-qlp and cg (Matrix Market n x 1)");
  app.add_option("--out", args.out, "where to write x (Matrix Market n x 1 array, %.17g)")
      ->required();
  app.add_option("--summary", args.summary, "where to write a JSON summary");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fisher_solve: " << e.what() << "\n(run with --help for the options)\n";
    return 2;
  }

  auto bad_input = [](const std::string& what) {
    std::cerr << "fisher_solve: bad input: " << what << "\n";
    return 2;
  };
  if (args.matrix.empty() == args.factor.empty()) {
    return bad_input("give exactly one of --matrix A.mtx and --factor J.mtx");
  }
  if (args.solver == "woodbury" && args.factor.empty()) {
    return bad_input("--solver woodbury needs --factor J.mtx (A = (1/m) J^T J)");
  }
  if (!iterative(args.solver) && !args.x0.empty()) {
    return bad_input("--x0 applies to minres-qlp and cg only");
  }
  if (!std::isfinite(args.damping) || args.damping < 0) {
    return bad_input("--damping must be finite and >= 0");
  }
  if (args.solver == "woodbury" && !(args.damping > 0)) {
    return bad_input("--solver woodbury needs --damping > 0");
  }

  System system;
  Vector b, x;
  fs::SolveResult result;
  double residual = NAN;
  try {
    if (!args.matrix.empty()) {
      system.a = fs::read_matrix_market(args.matrix);
      if (system.a.rows() != system.a.cols()) {
        return bad_input(args.matrix + ": A is " + std::to_string(system.a.rows()) + " x " +
                         std::to_string(system.a.cols()) + ", expected square");
      }
      if (system.a.allFinite() &&
          (system.a - system.a.transpose()).norm() > 1e-12 * system.a.norm()) {
        return bad_input(args.matrix + ": A is not symmetric");
      }
    } else {
      system.j = fs::read_matrix_market(args.factor);
      const bool dense_solver =
          args.solver == "cholesky" || args.solver == "gauss-jordan" || args.solver == "eigen";
      if (dense_solver) {
        system.a = system.j.transpose() * system.j / static_cast<double>(system.j.rows());
      }
    }
    b = fs::read_matrix_market_vector(args.rhs);
    if (b.size() != system.size()) {
      return bad_input(args.rhs + ": b has size " + std::to_string(b.size()) + ", expected " +
                       std::to_string(system.size()));
    }
    result = run(args, system, b);
    if (result.ok()) residual = (b - system.apply(result.x) - args.damping * result.x).norm();
  } catch (const std::invalid_argument& e) {
    return bad_input(e.what());
  } catch (const std::runtime_error& e) {
    return bad_input(e.what());
  } catch (const std::bad_alloc&) {
    // The readers refuse what a file cannot hold; a system that fits its files but not memory.
    return bad_input("not enough memory for the system of " +
                     (args.matrix.empty() ? args.factor : args.matrix));
  }

  const int code = exit_code(result.status);
  const std::string status(fs::to_string(result.status));
  if (code == 0) {
    try {
      fs::write_matrix_market_vector(args.out, result.x,
                                     "fisher_solve --solver " + args.solver + ": " + status);
    } catch (const std::runtime_error& e) {
      std::cerr << "fisher_solve: " << e.what() << "\n";
      return 2;
    }
  }
  // Bad input (NaN or Inf in A or b) leaves an existing summary as it was, like x.
  if (!args.summary.empty() && code != 2) {
    const double bnorm = b.norm();
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    nlohmann::json j = {
        {"solver", args.solver},
        {"status", status},
        {"found_solution", code == 0},
        {"message", result.message},
        {"n", b.size()},
        {"damping", args.damping},
        {"iterations", result.stats.iterations},
        {"minres_iterations", result.stats.minres_iterations},
        {"qlp_iterations", result.stats.qlp_iterations},
        {"operator_applications", result.stats.operator_applications},
        {"residual_norm", number(residual)},
        {"relative_residual", number(bnorm > 0 ? residual / bnorm : residual)},
        {"solver_residual_estimate", number(result.stats.rnorm)},
        {"xnorm", number(code == 0 ? result.x.norm() : NAN)},
        {"anorm_estimate", number(result.stats.anorm)},
        {"acond_estimate", number(result.stats.acond)},
        {"seconds", result.stats.seconds},
        {"inputs",
         {{"matrix", args.matrix}, {"factor", args.factor}, {"rhs", args.rhs}, {"x0", args.x0}}},
        {"versions", {{"eigen", fs::eigen_version()}, {"suitesparse", fs::suitesparse_version()}}},
    };
    if (iterative(args.solver)) {
      j["rtol"] = args.rtol;
      if (args.maxit) j["maxit"] = *args.maxit;
    }
    std::ofstream out(args.summary);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "fisher_solve: cannot write the summary " << args.summary << "\n";
      return 2;
    }
  }
  std::cerr << "fisher_solve: " << args.solver << ": " << status << " (" << result.message << "), "
            << result.stats.iterations << " iterations, residual " << residual << "\n";
  if (code == 1) std::cerr << "fisher_solve: no solution found; " << args.out << " not written\n";
  if (code == 2) std::cerr << "fisher_solve: bad input: " << result.message << "\n";
  return code;
}
