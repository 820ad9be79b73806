#pragma once
// The study's methods are the solvers' registered methods (solvers/method_registry.hpp), named
// in per_update.csv as registered.

#include <fisherkit/solvers/method_registry.hpp>

#include <string_view>
#include <vector>

namespace fisherkit::bench {

/// A registered method; the registry owns it for the whole program.
using Method = const solvers::MethodInfo*;

/// The study's reference step is this method's solution, so it is not compared with itself.
inline constexpr std::string_view reference_method = "eigen";

/// The methods the study compares by default: every registered method but the reference, in
/// registry order (the order of per_update.csv).
std::vector<Method> study_methods();

/// The registered method of that name; std::invalid_argument naming the known ones.
inline Method find(std::string_view name) {
  return &solvers::method(name);
}

inline std::string_view to_string(Method m) {
  return m->name;
}

}  // namespace fisherkit::bench
