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

#include <Eigen/Core>

#include <string>

namespace fisherkit::solvers {

/// Reads a dense or coordinate Matrix Market matrix into a full dense matrix.
Eigen::MatrixXd read_matrix_market(const std::string& path);

/// Reads an n × 1 Matrix Market matrix (array or coordinate) as a vector; throws
/// std::runtime_error when the file does not hold exactly one column.
Eigen::VectorXd read_matrix_market_vector(const std::string& path);

/// Writes x as `matrix array real general`, n × 1, each value with %.17g (round-trips exactly).
/// `comment` (one line, may be empty) goes into a % line after the header.
void write_matrix_market_vector(const std::string& path, const Eigen::VectorXd& x,
                                const std::string& comment = "");

/// Writes a dense matrix as a `matrix array real` file with %.17g values: `symmetric` stores the
/// lower triangle only (the caller asserts that a is symmetric), otherwise `general`.
void write_matrix_market(const std::string& path, const Eigen::MatrixXd& a, bool symmetric,
                         const std::string& comment = "");

}  // namespace fisherkit::solvers
