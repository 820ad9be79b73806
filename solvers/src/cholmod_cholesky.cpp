#include "fisherkit/solvers/cholmod_cholesky.hpp"

#include "fisherkit/solvers/blas.hpp"
#include "fisherkit/solvers/detail/exact_checks.hpp"

#include <cholmod.h>

#include <cmath>
#include <optional>
#include <stdexcept>

namespace fisherkit::solvers {

namespace {

using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// cholmod_start / cholmod_finish for the lifetime of one solver; CHOLMOD stays silent (errors
// come back as statuses). Its supernodal factorisation calls the same OpenBLAS as the dense
// methods, so it runs on their thread count (one by default, see blas.hpp).
class Common {
 public:
  Common() {
    detail::ensure_blas_defaults();
    cholmod_start(&c_);
    c_.print = 0;
  }
  ~Common() { cholmod_finish(&c_); }
  Common(const Common&) = delete;
  Common& operator=(const Common&) = delete;
  cholmod_common* get() { return &c_; }

 private:
  cholmod_common c_;
};

// Copies a compressed-column Eigen matrix into a CHOLMOD sparse matrix of the given stype.
cholmod_sparse* to_cholmod(const Sparse& s, int stype, cholmod_common* c) {
  cholmod_sparse* a =
      cholmod_allocate_sparse(static_cast<size_t>(s.rows()), static_cast<size_t>(s.cols()),
                              static_cast<size_t>(s.nonZeros()), 1, 1, stype, CHOLMOD_REAL, c);
  if (a == nullptr) throw std::runtime_error("cholmod: out of memory allocating the matrix");
  auto* p = static_cast<int*>(a->p);
  auto* i = static_cast<int*>(a->i);
  auto* x = static_cast<double*>(a->x);
  for (Eigen::Index k = 0; k <= s.cols(); ++k) p[k] = s.outerIndexPtr()[k];
  for (Eigen::Index k = 0; k < s.nonZeros(); ++k) {
    i[k] = s.innerIndexPtr()[k];
    x[k] = s.valuePtr()[k];
  }
  return a;
}

// Smallest pivot of a numeric factor: L_jj² for LLᵀ, D_jj for LDLᵀ, simplicial or supernodal.
double smallest_pivot(const cholmod_factor* l) {
  double smallest = INFINITY;
  const auto* x = static_cast<const double*>(l->x);
  if (l->is_super) {
    const auto* super = static_cast<const int*>(l->super);
    const auto* pi = static_cast<const int*>(l->pi);
    const auto* px = static_cast<const int*>(l->px);
    for (size_t s = 0; s < l->nsuper; ++s) {
      const int columns = super[s + 1] - super[s];
      const int rows = pi[s + 1] - pi[s];
      for (int j = 0; j < columns; ++j) {
        const double d = x[px[s] + j * rows + j];
        smallest = std::min(smallest, d * d);
        if (std::isnan(d)) return d;
      }
    }
  } else {
    const auto* p = static_cast<const int*>(l->p);
    for (size_t j = 0; j < l->n; ++j) {
      const double d = x[p[j]];  // the diagonal comes first in each column
      const double pivot = l->is_ll ? d * d : d;
      if (std::isnan(pivot)) return pivot;
      smallest = std::min(smallest, pivot);
    }
  }
  return smallest;
}

}  // namespace

struct CholmodCholesky::Impl {
  Common common;
  cholmod_sparse* a = nullptr;  // F (unsymmetric, factor form) or the lower triangle of A
  cholmod_factor* l = nullptr;
  Eigen::Index n = 0;
  bool factor_form = false;
  bool finite = true;
  Vector diagonal;              // diag of A (before damping), for the pivot threshold
  double max_off_diagonal = 0;  // max |A_ij|, i != j (upper bound for the factor form)
  std::optional<double> factored_damping;
  Status factor_status = Status::solved_rtol;
  std::string factor_message;
  int factorizations = 0;
  double analysis_seconds = 0;

  ~Impl() {
    if (l != nullptr) cholmod_free_factor(&l, common.get());
    if (a != nullptr) cholmod_free_sparse(&a, common.get());
  }

  void analyze() {
    detail::Stopwatch clock;
    l = cholmod_analyze(a, common.get());
    if (l == nullptr) throw std::runtime_error("cholmod: symbolic analysis failed");
    analysis_seconds = clock.seconds();
  }

  double scale_of(double damping) const {
    double m = max_off_diagonal;
    for (Eigen::Index i = 0; i < n; ++i) m = std::max(m, std::abs(diagonal[i] + damping));
    return m;
  }

  void factorize(double damping) {
    if (factored_damping == damping) return;
    factored_damping.reset();
    double beta[2] = {damping, 0.0};
    cholmod_factorize_p(a, beta, nullptr, 0, l, common.get());
    ++factorizations;
    const double tol = detail::pivot_tolerance(n, scale_of(damping));
    const double pivot = n > 0 ? smallest_pivot(l) : 1.0;
    if (common.get()->status == CHOLMOD_NOT_POSDEF || l->minor < l->n || !(pivot > tol)) {
      factor_status = Status::not_positive_definite;
      factor_message =
          "cholmod: A + d I is not positive definite (a pivot is <= n * eps * "
          "max|A + d I| = " +
          detail::format(tol) + ")";
    } else if (common.get()->status < CHOLMOD_OK) {
      throw std::runtime_error("cholmod: numeric factorisation failed (status " +
                               std::to_string(common.get()->status) + ")");
    } else {
      factor_status = Status::solved_rtol;
      factor_message = "cholmod: solved";
    }
    factored_damping = damping;
  }
};

CholmodCholesky::CholmodCholesky(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CholmodCholesky::CholmodCholesky(CholmodCholesky&&) noexcept = default;
CholmodCholesky& CholmodCholesky::operator=(CholmodCholesky&&) noexcept = default;
CholmodCholesky::~CholmodCholesky() = default;

CholmodCholesky CholmodCholesky::from_factor(const Eigen::SparseMatrix<double>& j, double scale) {
  if (j.rows() < 1 || j.cols() < 1) {
    throw std::invalid_argument("cholmod: the factor J must have at least one row and column");
  }
  if (!(scale > 0)) scale = 1.0 / static_cast<double>(j.rows());
  if (!std::isfinite(scale)) throw std::invalid_argument("cholmod: scale must be finite");
  auto impl = std::make_unique<Impl>();
  impl->n = j.cols();
  impl->factor_form = true;
  Sparse f = std::sqrt(scale) * Sparse(j.transpose());
  f.makeCompressed();
  impl->finite = Eigen::Map<const Vector>(f.valuePtr(), f.nonZeros()).allFinite();
  // diag(s JᵀJ) = s ‖J e_i‖²; an off-diagonal entry of a PSD matrix never exceeds the largest
  // diagonal one, so the diagonal alone gives max|A + d I|.
  impl->diagonal = Vector::Zero(impl->n);
  for (int k = 0; k < f.outerSize(); ++k) {
    for (Sparse::InnerIterator it(f, k); it; ++it)
      impl->diagonal[it.row()] += it.value() * it.value();
  }
  impl->a = to_cholmod(f, 0, impl->common.get());
  impl->analyze();
  return CholmodCholesky(std::move(impl));
}

CholmodCholesky CholmodCholesky::from_factor(const Matrix& j, double scale) {
  return from_factor(Eigen::SparseMatrix<double>(j.sparseView(1.0, 0.0)), scale);
}

CholmodCholesky CholmodCholesky::from_symmetric(const Eigen::SparseMatrix<double>& a) {
  if (a.rows() != a.cols()) {
    throw std::invalid_argument("cholmod: the matrix is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", expected square");
  }
  auto impl = std::make_unique<Impl>();
  impl->n = a.rows();
  Sparse lower = a.triangularView<Eigen::Lower>();
  lower.makeCompressed();
  impl->finite = Eigen::Map<const Vector>(lower.valuePtr(), lower.nonZeros()).allFinite();
  impl->diagonal = Vector::Zero(impl->n);
  for (int k = 0; k < lower.outerSize(); ++k) {
    for (Sparse::InnerIterator it(lower, k); it; ++it) {
      if (it.row() == it.col()) {
        impl->diagonal[it.row()] = it.value();
      } else {
        impl->max_off_diagonal = std::max(impl->max_off_diagonal, std::abs(it.value()));
      }
    }
  }
  impl->a = to_cholmod(lower, -1, impl->common.get());
  impl->analyze();
  return CholmodCholesky(std::move(impl));
}

CholmodCholesky CholmodCholesky::from_symmetric(const Matrix& a) {
  if (a.rows() != a.cols()) {
    throw std::invalid_argument("cholmod: the matrix is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", expected square");
  }
  // Keep explicit zeros of the lower triangle out, but NaN entries in (they must be reported).
  Matrix lower = a.triangularView<Eigen::Lower>();
  return from_symmetric(Eigen::SparseMatrix<double>(lower.sparseView(1.0, 0.0)));
}

bool CholmodCholesky::replace_factor(const Matrix& j, double scale) {
  Impl& im = *impl_;
  if (!im.factor_form) {
    throw std::invalid_argument("cholmod: replace_factor needs a solver made by from_factor");
  }
  const auto m = static_cast<Eigen::Index>(im.a->ncol);  // F = √s Jᵀ is p × m
  if (j.rows() != m || j.cols() != im.n) {
    throw std::invalid_argument("cholmod: replace_factor got a " + std::to_string(j.rows()) +
                                " x " + std::to_string(j.cols()) + " J, the analysis is for " +
                                std::to_string(m) + " x " + std::to_string(im.n));
  }
  if (!(scale > 0)) scale = 1.0 / static_cast<double>(m);
  if (!std::isfinite(scale)) throw std::invalid_argument("cholmod: scale must be finite");
  // Column k of F is row k of J: write it into the analysed pattern, counting what lands there
  // against J's own nonzeros to detect one outside it.
  const double root = std::sqrt(scale);
  const auto* p = static_cast<const int*>(im.a->p);
  const auto* i = static_cast<const int*>(im.a->i);
  auto* x = static_cast<double*>(im.a->x);
  Eigen::Index placed = 0;
  im.diagonal.setZero();
  for (Eigen::Index k = 0; k < m; ++k) {
    for (int e = p[k]; e < p[k + 1]; ++e) {
      const double v = root * j(k, i[e]);
      x[e] = v;
      im.diagonal[i[e]] += v * v;
      if (v != 0) ++placed;
    }
  }
  const Eigen::Index nonzeros = (j.array() != 0).count();
  if (placed != nonzeros) {
    *this = from_factor(j, scale);
    return false;
  }
  im.finite = Eigen::Map<const Vector>(x, static_cast<Eigen::Index>(p[m])).allFinite();
  im.factored_damping.reset();
  return true;
}

Eigen::Index CholmodCholesky::size() const {
  return impl_->n;
}
int CholmodCholesky::factorizations() const {
  return impl_->factorizations;
}
double CholmodCholesky::analysis_seconds() const {
  return impl_->analysis_seconds;
}

SolveResult CholmodCholesky::solve(ConstVectorRef b, double damping) {
  detail::Stopwatch clock;
  detail::require_size(b.size(), impl_->n, "cholmod", "the right-hand side b");
  detail::require_damping(damping, "cholmod");
  SolveResult r;
  if (!impl_->finite) {
    r = detail::failure(impl_->n, Status::non_finite,
                        impl_->factor_form ? "cholmod: the factor J has a non-finite entry"
                                           : "cholmod: the matrix A has a non-finite entry");
  } else if (!b.allFinite()) {
    r = detail::failure(impl_->n, Status::non_finite,
                        "cholmod: the right-hand side b has a non-finite entry");
  } else if (b.isZero(0)) {
    r = detail::zero_solution(impl_->n);
  } else {
    impl_->factorize(damping);
    if (impl_->factor_status != Status::solved_rtol) {
      r = detail::failure(impl_->n, impl_->factor_status, impl_->factor_message);
    } else {
      cholmod_common* c = impl_->common.get();
      cholmod_dense* rhs = cholmod_allocate_dense(static_cast<size_t>(impl_->n), 1,
                                                  static_cast<size_t>(impl_->n), CHOLMOD_REAL, c);
      if (rhs == nullptr) throw std::runtime_error("cholmod: out of memory");
      Eigen::Map<Vector>(static_cast<double*>(rhs->x), impl_->n) = b;
      cholmod_dense* x = cholmod_solve(CHOLMOD_A, impl_->l, rhs, c);
      cholmod_free_dense(&rhs, c);
      if (x == nullptr) throw std::runtime_error("cholmod: solve failed");
      r.x = Eigen::Map<const Vector>(static_cast<const double*>(x->x), impl_->n);
      cholmod_free_dense(&x, c);
      if (!r.x.allFinite()) {
        r = detail::failure(impl_->n, Status::non_finite, "cholmod: the solution is non-finite");
      } else {
        r.status = Status::solved_rtol;
        r.message = impl_->factor_message;
        r.stats.iterations = 1;
        r.stats.xnorm = r.x.norm();
      }
    }
  }
  r.stats.seconds = clock.seconds();
  return r;
}

}  // namespace fisherkit::solvers
