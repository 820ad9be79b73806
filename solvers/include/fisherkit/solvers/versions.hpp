#pragma once
// Versions of the numerical libraries this build uses, for reports and benchmark contexts.

#include <string>

namespace fisherkit::solvers {

std::string eigen_version();        ///< e.g. "3.4.0"
std::string cholmod_version();      ///< e.g. "3.0.14" (SuiteSparse's CHOLMOD)
std::string suitesparse_version();  ///< e.g. "5.12.0"

}  // namespace fisherkit::solvers
