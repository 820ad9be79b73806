#pragma once
// Matrix Market I/O for standalone linear systems: a symmetric (or general) matrix A, and n × 1
// dense arrays for b and x (the format of ../shared/golden/solvers, readable by scipy.io.mmread).
//
// Reading accepts `matrix array|coordinate real|integer|double general|symmetric`. A symmetric file
// stores the lower triangle (array: column by column from the diagonal down; coordinate: i >= j,
// an upper-triangle entry is mirrored as well); the result is always the full matrix. Non-finite
// numbers ("nan", "inf") are read as they are: rejecting NaN in A is the solvers' job (they report
// Status::non_finite). Everything else that is wrong (missing or foreign header, bad size line,
// unparsable or trailing tokens, indices out of range, duplicate coordinates, too few or too many
// entries) throws std::runtime_error naming the file and the line.
//
// Nothing is allocated before the size line has been checked against what the file can hold: an
// array file needs at least 2 bytes an entry ("0" and a newline), a coordinate file at least 6
// ("1 1 0" and a newline), so a header announcing more entries than the file's size allows is
// refused (file and line of the size line named), as is a coordinate file announcing more entries
// than its matrix has. The dense result must also fit in MatrixMarketLimits::max_dense_bytes.

#include <Eigen/Core>

#include <cstddef>
#include <string>

namespace fisherkit::solvers {

struct MatrixMarketLimits {
  /// The most bytes the dense matrix read may take (a coordinate file of a few bytes can announce
  /// a matrix of any size). 0: half of this machine's physical memory.
  std::size_t max_dense_bytes = 0;
};

/// Reads a dense or coordinate Matrix Market matrix into a full dense matrix.
Eigen::MatrixXd read_matrix_market(const std::string& path, const MatrixMarketLimits& limits = {});

/// Reads an n × 1 Matrix Market matrix (array or coordinate) as a vector; throws
/// std::runtime_error when the file does not hold exactly one column (checked on the size line,
/// before anything is read).
Eigen::VectorXd read_matrix_market_vector(const std::string& path,
                                          const MatrixMarketLimits& limits = {});

/// Writes x as `matrix array real general`, n × 1, each value with %.17g (round-trips exactly).
/// `comment` (one line, may be empty) goes into a % line after the header.
void write_matrix_market_vector(const std::string& path, const Eigen::VectorXd& x,
                                const std::string& comment = "");

/// Writes a dense matrix as a `matrix array real` file with %.17g values: `symmetric` stores the
/// lower triangle only (the caller asserts that a is symmetric), otherwise `general`.
void write_matrix_market(const std::string& path, const Eigen::MatrixXd& a, bool symmetric,
                         const std::string& comment = "");

}  // namespace fisherkit::solvers
