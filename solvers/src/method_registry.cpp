#include "fisherkit/solvers/method_registry.hpp"

#include <stdexcept>

namespace fisherkit::solvers {

// Each method's entry lives in its own file under methods/.
extern const MethodInfo minres_qlp_method, cg_method, minres_qlp_jacobi_method, cg_jacobi_method,
    kfac_method, gauss_jordan_method, lapack_inverse_method, cholesky_method, cholmod_method,
    woodbury_method, eigen_method;

namespace {
// The registry: one line per method, in the order tables and reports list them (Krylov, then
// approximate, then exact).
const MethodInfo* const kMethods[] = {
    &minres_qlp_method,         //
    &cg_method,                 //
    &minres_qlp_jacobi_method,  //
    &cg_jacobi_method,          //
    &kfac_method,               //
    &gauss_jordan_method,
    &lapack_inverse_method,
    &cholesky_method,
    &cholmod_method,
    &woodbury_method,
    &eigen_method,
};
}  // namespace

std::span<const MethodInfo* const> methods() {
  return kMethods;
}

const MethodInfo* find_method(std::string_view name) {
  for (const MethodInfo* m : kMethods)
    if (m->name == name) return m;
  return nullptr;
}

std::string method_list() {
  std::string s;
  for (const MethodInfo* m : kMethods) s += (s.empty() ? "" : ", ") + std::string(m->name);
  return s;
}

const MethodInfo& method(std::string_view name) {
  if (const MethodInfo* m = find_method(name)) return *m;
  throw std::invalid_argument("unknown solver '" + std::string(name) +
                              "' (known: " + method_list() + ")");
}

std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (const MethodInfo* m : kMethods) names.emplace_back(m->name);
  return names;
}

std::unique_ptr<SolveMethod> make_method(std::string_view name, const MethodSettings& settings) {
  return method(name).make(settings);
}

Input SolveMethod::choose_input(const SystemSource& system) const {
  for (Input i : info_->inputs)
    if (system.provides(i)) return i;
  std::string wants, has;
  for (Input i : info_->inputs) wants += (wants.empty() ? "" : " or ") + std::string(to_string(i));
  for (Input i : all_inputs)
    if (system.provides(i)) has += (has.empty() ? "" : ", ") + std::string(to_string(i));
  throw std::invalid_argument("the " + std::string(info_->name) + " method needs " + wants +
                              "; this system provides " + has);
}

void validate(const KrylovSettings& k) {
  const auto errors = range_errors(k);
  if (errors.empty()) return;
  std::string msg = "Krylov settings:";
  for (const auto& e : errors) msg += " " + e + ";";
  msg.pop_back();
  throw std::invalid_argument(msg);
}

}  // namespace fisherkit::solvers
