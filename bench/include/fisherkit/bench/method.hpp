#pragma once
// The ways the study solves (F + d I) x = g, named as they appear in per_update.csv.

#include <array>
#include <optional>
#include <string_view>

namespace fisherkit::bench {

enum class Method {
  minres_qlp,    ///< MINRES-QLP on the matrix-free Fisher operator
  cg,            ///< conjugate gradient on the matrix-free Fisher operator
  gauss_jordan,  ///< Gauss-Jordan inverse of the explicit F + d I (the paper's "true inverse")
  cholesky,      ///< dense Cholesky of the explicit F + d I
  cholmod,       ///< CHOLMOD factorisation of (1/n) JᵀJ + d I from the explicit Jacobian J
  woodbury,      ///< Woodbury identity through the layer-wise Gram matrix J Jᵀ (J never formed)
};

inline constexpr std::array<Method, 6> all_methods = {Method::minres_qlp,   Method::cg,
                                                      Method::gauss_jordan, Method::cholesky,
                                                      Method::cholmod,      Method::woodbury};

constexpr std::string_view to_string(Method m) {
  switch (m) {
    case Method::minres_qlp: return "minres-qlp";
    case Method::cg: return "cg";
    case Method::gauss_jordan: return "gauss-jordan";
    case Method::cholesky: return "cholesky";
    case Method::cholmod: return "cholmod";
    case Method::woodbury: return "woodbury";
  }
  return "unknown";
}

constexpr std::optional<Method> parse_method(std::string_view name) {
  for (Method m : all_methods) {
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

/// The iterative methods stop at a tolerance; the others are exact up to rounding.
constexpr bool is_iterative(Method m) {
  return m == Method::minres_qlp || m == Method::cg;
}

}  // namespace fisherkit::bench
