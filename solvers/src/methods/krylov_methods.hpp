#pragma once
// Internal: what the two Krylov methods' registry entries share — the source seen as an operator.

#include "fisherkit/solvers/linear_operator.hpp"
#include "fisherkit/solvers/system_source.hpp"

namespace fisherkit::solvers::detail {

inline auto source_operator(SystemSource& s) {
  return make_operator(s.size(), [&s](ConstVectorRef x, VectorRef y) { s.apply(x, y); });
}

}  // namespace fisherkit::solvers::detail
