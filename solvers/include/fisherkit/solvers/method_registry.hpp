#pragma once
// Every solve method, registered once (solvers/src/method_registry.cpp, one line per method).
//
//   const auto& info = solvers::method("cg");           // throws naming the known methods
//   auto cg = info.make(solvers::MethodSettings::from(krylov));
//   cg->solve(system, g, damping, result);

#include "fisherkit/solvers/solve_method.hpp"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace fisherkit::solvers {

/// All methods, in the order tables and reports list them.
std::span<const MethodInfo* const> methods();

/// nullptr when no method has that name.
const MethodInfo* find_method(std::string_view name);

/// The method of that name; std::invalid_argument "unknown solver 'x' (known: …)" otherwise.
const MethodInfo& method(std::string_view name);

/// The names of all methods, in registry order.
std::vector<std::string> method_names();

/// "minres-qlp, cg, …" for messages.
std::string method_list();

/// Builds the named method (method(name).make(settings)).
std::unique_ptr<SolveMethod> make_method(std::string_view name, const MethodSettings& settings);

}  // namespace fisherkit::solvers
