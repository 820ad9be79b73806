// fisher_solve: solve (A + d I) x = b, A symmetric from a Matrix Market file (or A = (1/m) JᵀJ
// from a factor file), with any fisherkit solver; writes x as a Matrix Market n × 1 array and an
// optional JSON summary.
//
// Exit status: 0 a solution was found (including a minimum-length least-squares solution);
// 1 the solver stopped without one (iteration cap, not positive definite, singular, nonpositive
// curvature, ...); 2 bad input (options, files, sizes, NaN or Inf in A or b). A message always goes
// to stderr. x is written only when a solution was found; existing files are never truncated on
// failure.

#include "fisherkit/cli/checks.hpp"
#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/matrix_market.hpp"
#include "fisherkit/solvers/method_registry.hpp"
#include "fisherkit/solvers/versions.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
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
  std::optional<double> maxxnorm, acondlim, trancond;
  std::optional<int> threads;
};

// What each input file gives a method, in the flag a user would add.
std::string flag_for(fs::Input i) {
  switch (i) {
    case fs::Input::products:
    case fs::Input::matrix:
    case fs::Input::diagonal: return "--matrix A.mtx (or --factor J.mtx)";
    case fs::Input::factor:
    case fs::Input::gram: return "--factor J.mtx (A = (1/m) J^T J)";
    case fs::Input::kronecker:
      return "the Kronecker factors of a network's layer blocks, which no Matrix Market file "
             "holds (bench_inversion and ngdqn train give them)";
  }
  return "";
}

// Whether the file given holds what a method works from: A (and so its products and diagonal),
// or J, which gives A too. Neither has a network's layers to factor.
bool file_gives(bool factor_file, fs::Input i) {
  switch (i) {
    case fs::Input::products:
    case fs::Input::matrix:
    case fs::Input::diagonal: return true;
    case fs::Input::factor:
    case fs::Input::gram: return factor_file;
    case fs::Input::kronecker: return false;
  }
  return false;
}

fs::MethodSettings settings_of(const Arguments& args, const Vector& x0) {
  fs::MethodSettings s;
  s.rtol = args.rtol;
  s.maxit = args.maxit;
  s.x0 = x0;
  s.maxxnorm = args.maxxnorm;
  s.acondlim = args.acondlim;
  s.trancond = args.trancond;
  // The plain Woodbury formula loses accuracy to cancellation when d is small against s‖G‖; one
  // refinement step brings it to a dense Cholesky's level, which a one-off solve can afford.
  s.refinement_steps = 1;
  return s;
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
  for (const fs::MethodInfo* m : fs::methods())
    solver_help += "\n  " + std::string(m->name) + ": " + std::string(m->summary);
  app.add_option("--solver", args.solver, solver_help)
      ->required()
      ->check(CLI::IsMember(fs::method_names()));
  app.add_option("--matrix", args.matrix,
                 "symmetric A (Matrix Market array or coordinate, lower triangle stored)");
  app.add_option("--factor", args.factor, "J (m x p, Matrix Market): A = (1/m) J^T J");
  app.add_option("--rhs", args.rhs, "b (Matrix Market n x 1 array)")->required();
  app.add_option("--damping", args.damping, "d >= 0 in (A + d I) (woodbury: d > 0)")
      ->default_val(0.0);
  app.add_option("--rtol", args.rtol,
                 "relative tolerance of the Krylov solvers (minres-qlp, cg, *-jacobi)")
      ->default_val(1e-10)
      ->check(fisherkit::cli::positive_number());
  app.add_option("--maxit", args.maxit,
                 "iteration cap of the Krylov solvers (default 4n minres-qlp, 2n cg)")
      ->check(fisherkit::cli::integer_at_least(1));
  app.add_option("--maxxnorm", args.maxxnorm,
                 "minres-qlp(-jacobi): stop when the estimate of ||x|| exceeds this (default: the "
                 "solver's)")
      ->check(fisherkit::cli::positive_number());
  app.add_option("--acondlim", args.acondlim,
                 "minres-qlp(-jacobi): stop when the condition estimate exceeds this (default: the "
                 "solver's)")
      ->check(fisherkit::cli::positive_number());
  app.add_option(
         "--trancond", args.trancond,
         "minres-qlp(-jacobi): switch from MINRES to QLP steps past this condition estimate")
      ->check(fisherkit::cli::positive_number());
  app.add_option("--x0", args.x0, "warm start for the Krylov solvers (Matrix Market n x 1)");
  app.add_option("--threads", args.threads, std::string(fs::BlasSettings::threads_doc))
      ->check(fisherkit::cli::in_range(fs::BlasSettings::threads_range));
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
  const fs::MethodInfo& method = fs::method(args.solver);
  const bool given = [&] {
    for (fs::Input i : method.inputs)
      if (file_gives(!args.factor.empty(), i)) return true;
    return false;
  }();
  if (!given) {
    return bad_input("--solver " + args.solver + " needs " + flag_for(method.inputs.front()));
  }
  if (!method.iterative() && !args.x0.empty()) {
    return bad_input("--x0 applies to the iterative solvers only");
  }
  const bool minres_qlp = args.solver.rfind("minres-qlp", 0) == 0;
  if (!minres_qlp && (args.maxxnorm || args.acondlim || args.trancond)) {
    return bad_input(
        "--maxxnorm, --acondlim and --trancond apply to minres-qlp and minres-qlp-jacobi only");
  }
  if (!std::isfinite(args.damping) || args.damping < 0) {
    return bad_input("--damping must be finite and >= 0");
  }
  if (method.needs_positive_damping && !(args.damping > 0)) {
    return bad_input("--solver " + args.solver + " needs --damping > 0");
  }

  if (args.threads) fs::set_blas_threads(*args.threads);

  Matrix a, j;
  std::unique_ptr<fs::SystemSource> system;
  Vector b;
  fs::SolveResult result;
  double residual = NAN;
  try {
    if (!args.matrix.empty()) {
      a = fs::read_matrix_market(args.matrix);
      if (a.rows() != a.cols()) {
        return bad_input(args.matrix + ": A is " + std::to_string(a.rows()) + " x " +
                         std::to_string(a.cols()) + ", expected square");
      }
      if (a.allFinite() && (a - a.transpose()).norm() > 1e-12 * a.norm()) {
        return bad_input(args.matrix + ": A is not symmetric");
      }
      system = std::make_unique<fs::MatrixSystem>(a);
    } else {
      j = fs::read_matrix_market(args.factor);
      system = std::make_unique<fs::FactorSystem>(j);
    }
    b = fs::read_matrix_market_vector(args.rhs);
    if (b.size() != system->size()) {
      return bad_input(args.rhs + ": b has size " + std::to_string(b.size()) + ", expected " +
                       std::to_string(system->size()));
    }
    Vector x0;
    if (!args.x0.empty()) {
      x0 = fs::read_matrix_market_vector(args.x0);
      if (x0.size() != b.size()) {
        return bad_input(args.x0 + ": x0 has size " + std::to_string(x0.size()) + ", expected " +
                         std::to_string(b.size()));
      }
    }
    method.make(settings_of(args, x0))->solve(*system, b, args.damping, result);
    if (result.ok()) {
      Vector ax(b.size());
      system->apply(result.x, ax);
      residual = (b - ax - args.damping * result.x).stableNorm();
    }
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
    const double bnorm = b.stableNorm();
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    nlohmann::json summary = {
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
        {"xnorm", number(code == 0 ? result.x.stableNorm() : NAN)},
        {"anorm_estimate", number(result.stats.anorm)},
        {"acond_estimate", number(result.stats.acond)},
        {"seconds", result.stats.seconds},
        {"inputs",
         {{"matrix", args.matrix}, {"factor", args.factor}, {"rhs", args.rhs}, {"x0", args.x0}}},
        {"blas_threads", fs::blas_threads()},
        {"versions",
         {{"eigen", fs::eigen_version()},
          {"suitesparse", fs::suitesparse_version()},
          {"blas", fs::blas_version()}}},
    };
    if (method.iterative()) {
      summary["rtol"] = args.rtol;
      if (args.maxit) summary["maxit"] = *args.maxit;
      if (args.maxxnorm) summary["maxxnorm"] = *args.maxxnorm;
      if (args.acondlim) summary["acondlim"] = *args.acondlim;
      if (args.trancond) summary["trancond"] = *args.trancond;
    }
    std::ofstream out(args.summary);
    out << summary.dump(2) << "\n";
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
