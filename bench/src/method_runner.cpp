#include "fisherkit/bench/method_runner.hpp"

#include "cholmod_run.hpp"

#include <stdexcept>

namespace fisherkit::bench {

struct MethodRunner::Cholmod {
  detail::CholmodRun run;
};

MethodRunner::MethodRunner(KrylovSettings krylov)
    : krylov_(krylov), cholmod_(std::make_unique<Cholmod>()) {}
MethodRunner::~MethodRunner() = default;
MethodRunner::MethodRunner(MethodRunner&&) noexcept = default;
MethodRunner& MethodRunner::operator=(MethodRunner&&) noexcept = default;

MethodRun MethodRunner::run(Method method, const FisherSystem& s) {
  switch (method) {
    case Method::minres_qlp: return detail::run_minres_qlp(s, krylov_);
    case Method::cg: return detail::run_cg(s, krylov_);
    case Method::gauss_jordan: return detail::run_gauss_jordan(s);
    case Method::cholesky: return detail::run_cholesky(s);
    case Method::cholmod: return cholmod_->run.run(s);
    case Method::woodbury: return detail::run_woodbury(s);
  }
  throw std::invalid_argument("MethodRunner: unknown method");
}

}  // namespace fisherkit::bench
