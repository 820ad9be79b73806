#include "fisherkit/solvers/versions.hpp"

#include <cholmod.h>
#include <Eigen/Core>

namespace fisherkit::solvers {

std::string eigen_version() {
  return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
         std::to_string(EIGEN_MINOR_VERSION);
}

std::string cholmod_version() {
  return std::to_string(CHOLMOD_MAIN_VERSION) + "." + std::to_string(CHOLMOD_SUB_VERSION) + "." +
         std::to_string(CHOLMOD_SUBSUB_VERSION);
}

std::string suitesparse_version() {
  return std::to_string(SUITESPARSE_MAIN_VERSION) + "." + std::to_string(SUITESPARSE_SUB_VERSION) +
         "." + std::to_string(SUITESPARSE_SUBSUB_VERSION);
}

}  // namespace fisherkit::solvers
