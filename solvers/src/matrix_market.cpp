#include "fisherkit/solvers/matrix_market.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace fisherkit::solvers {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Reads a file line by line, skipping blank and % comment lines, and remembers the line number
// so every error can say where it happened.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path) {
    if (!in_) fail_at(0, "cannot open file");
  }

  bool raw_line(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }

  // Next line that is neither blank nor a comment; false at end of file.
  bool data_line(std::string& line) {
    while (raw_line(line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '%') continue;
      return true;
    }
    return false;
  }

  [[noreturn]] void fail(const std::string& what) const { fail_at(number_, what); }
  [[noreturn]] void fail_at(long line, const std::string& what) const {
    std::ostringstream os;
    os << path_;
    if (line > 0) os << ":" << line;
    os << ": " << what;
    throw std::runtime_error(os.str());
  }

 private:
  std::string path_;
  std::ifstream in_;
  long number_ = 0;
};

// Splits a data line into exactly `count` tokens, failing on fewer or more.
std::vector<std::string> tokens(const std::string& line, std::size_t count, LineReader& reader) {
  std::istringstream is(line);
  std::vector<std::string> out;
  std::string t;
  while (is >> t) out.push_back(t);
  if (out.size() != count) {
    reader.fail("expected " + std::to_string(count) + " value(s) on the line, found " +
                std::to_string(out.size()));
  }
  return out;
}

double parse_double(const std::string& token, LineReader& reader) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  // ERANGE on underflow still yields a usable (denormal or zero) value; on overflow strtod gives
  // ±HUGE_VAL = ±Inf, which is kept like any other non-finite entry.
  if (end == token.c_str() || *end != '\0') reader.fail("not a number: '" + token + "'");
  return v;
}

long parse_index(const std::string& token, LineReader& reader, const char* what) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE || v < 0) {
    reader.fail(std::string("bad ") + what + ": '" + token + "'");
  }
  return v;
}

}  // namespace

namespace {

// The file's size in bytes, or nullopt when it is not a regular file (a pipe, a device), whose
// size says nothing.
std::optional<std::uintmax_t> regular_file_size(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return std::nullopt;
  return size;
}

std::size_t default_max_dense_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return std::size_t{1} << 32;
  return static_cast<std::size_t>(pages) / 2 * static_cast<std::size_t>(page_size);
}

// Smallest bytes an entry takes: "0\n" in an array file, "1 1 0\n" in a coordinate file. The last
// entry may lack its newline.
constexpr std::uintmax_t kMinArrayEntryBytes = 2;
constexpr std::uintmax_t kMinCoordinateEntryBytes = 6;

std::string gib(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return text;
}

Eigen::MatrixXd read(const std::string& path, const MatrixMarketLimits& limits, bool one_column) {
  LineReader reader(path);
  std::string line;
  if (!reader.raw_line(line)) reader.fail_at(1, "empty file (expected a %%MatrixMarket header)");
  std::istringstream header(line);
  std::string banner, object, format, field, symmetry, extra;
  header >> banner >> object >> format >> field >> symmetry;
  if (banner != "%%MatrixMarket") reader.fail("missing %%MatrixMarket header");
  object = lower(object);
  format = lower(format);
  field = lower(field);
  symmetry = lower(symmetry);
  if (object != "matrix") reader.fail("unsupported object '" + object + "' (expected matrix)");
  if (format != "array" && format != "coordinate") {
    reader.fail("unsupported format '" + format + "' (expected array or coordinate)");
  }
  if (field != "real" && field != "integer" && field != "double") {
    reader.fail("unsupported field '" + field + "' (expected real or integer)");
  }
  if (symmetry != "general" && symmetry != "symmetric") {
    reader.fail("unsupported symmetry '" + symmetry + "' (expected general or symmetric)");
  }
  if (header >> extra) reader.fail("unexpected token '" + extra + "' in the header");
  const bool coordinate = format == "coordinate";
  const bool symmetric = symmetry == "symmetric";

  if (!reader.data_line(line)) reader.fail("missing size line");
  const auto size = tokens(line, coordinate ? 3 : 2, reader);
  const long rows = parse_index(size[0], reader, "row count");
  const long cols = parse_index(size[1], reader, "column count");
  if (symmetric && rows != cols) reader.fail("a symmetric matrix must be square");
  if (one_column && cols != 1) {
    reader.fail("expected an n x 1 matrix, the size line announces " + std::to_string(rows) +
                " x " + std::to_string(cols));
  }
  const std::string announced = std::to_string(rows) + " x " + std::to_string(cols);
  // rows and cols are at most LONG_MAX, so their product fits in 128 bits.
  __extension__ typedef unsigned __int128 u128;
  const u128 cells = static_cast<u128>(rows) * static_cast<u128>(cols);
  // Entries the matrix has (a symmetric file stores the lower triangle).
  const u128 stored =
      symmetric ? static_cast<u128>(rows) * (static_cast<u128>(rows) + 1) / 2 : cells;
  const std::optional<std::uintmax_t> file_bytes = regular_file_size(path);
  const auto more_than_file_holds = [&](u128 entries, std::uintmax_t min_bytes) {
    return file_bytes && entries > 0 && entries * min_bytes - 1 > static_cast<u128>(*file_bytes);
  };
  long nnz = 0;
  if (coordinate) {
    nnz = parse_index(size[2], reader, "entry count");
    if (static_cast<u128>(nnz) > stored) {
      reader.fail("the size line announces " + std::to_string(nnz) + " entries, more than a " +
                  announced + (symmetric ? " symmetric" : "") + " matrix has");
    }
    if (more_than_file_holds(static_cast<u128>(nnz), kMinCoordinateEntryBytes)) {
      reader.fail("the size line announces " + std::to_string(nnz) +
                  " entries, more than the file's " + std::to_string(*file_bytes) +
                  " bytes can hold (at least " + std::to_string(kMinCoordinateEntryBytes) +
                  " bytes an entry)");
    }
  } else if (more_than_file_holds(stored, kMinArrayEntryBytes)) {
    reader.fail("the size line announces a " + announced + " array (" +
                (stored > static_cast<u128>(std::numeric_limits<std::uint64_t>::max())
                     ? std::string("more than 2^64")
                     : std::to_string(static_cast<std::uint64_t>(stored))) +
                " entries), more than the file's " + std::to_string(*file_bytes) +
                " bytes can hold (at least " + std::to_string(kMinArrayEntryBytes) +
                " bytes an entry)");
  }
  const std::size_t max_bytes =
      limits.max_dense_bytes > 0 ? limits.max_dense_bytes : default_max_dense_bytes();
  // The dense matrix, and for a coordinate file one bit a cell to find duplicates.
  const double dense_bytes =
      static_cast<double>(cells) * (sizeof(double) + (coordinate ? 0.125 : 0));
  if (dense_bytes > static_cast<double>(max_bytes)) {
    reader.fail("a " + announced + " matrix needs " + gib(dense_bytes) +
                " as a dense matrix, more than the " + gib(static_cast<double>(max_bytes)) +
                " this reader may use");
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, cols);

  if (!coordinate) {
    for (long j = 0; j < cols; ++j) {
      for (long i = symmetric ? j : 0; i < rows; ++i) {
        if (!reader.data_line(line)) {
          reader.fail("file ends early: entry (" + std::to_string(i + 1) + ", " +
                      std::to_string(j + 1) + ") missing");
        }
        const double v = parse_double(tokens(line, 1, reader)[0], reader);
        a(i, j) = v;
        if (symmetric) a(j, i) = v;
      }
    }
  } else {
    std::vector<bool> seen(static_cast<std::size_t>(cells), false);
    for (long k = 0; k < nnz; ++k) {
      if (!reader.data_line(line)) {
        reader.fail("file ends early: " + std::to_string(k) + " of " + std::to_string(nnz) +
                    " entries read");
      }
      const auto t = tokens(line, 3, reader);
      const long i = parse_index(t[0], reader, "row index");
      const long j = parse_index(t[1], reader, "column index");
      if (i < 1 || i > rows || j < 1 || j > cols) {
        reader.fail("index (" + t[0] + ", " + t[1] + ") out of range");
      }
      const double v = parse_double(t[2], reader);
      const auto key = static_cast<std::size_t>((j - 1) * rows + (i - 1));
      const auto mirror = static_cast<std::size_t>((i - 1) * rows + (j - 1));
      if (seen[key] || (symmetric && seen[mirror])) {
        reader.fail("duplicate entry (" + t[0] + ", " + t[1] + ")");
      }
      seen[key] = true;
      a(i - 1, j - 1) = v;
      if (symmetric) {
        seen[mirror] = true;
        a(j - 1, i - 1) = v;
      }
    }
  }
  if (reader.data_line(line)) reader.fail("unexpected data after the last entry");
  return a;
}

}  // namespace

Eigen::MatrixXd read_matrix_market(const std::string& path, const MatrixMarketLimits& limits) {
  return read(path, limits, false);
}

Eigen::VectorXd read_matrix_market_vector(const std::string& path,
                                          const MatrixMarketLimits& limits) {
  return read(path, limits, true).col(0);
}

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::unique_ptr<std::FILE, FileCloser> open_for_writing(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "w"));
  if (!f) throw std::runtime_error(path + ": cannot open file for writing");
  return f;
}

void finish(std::unique_ptr<std::FILE, FileCloser> f, const std::string& path) {
  const bool write_error = std::ferror(f.get()) != 0;
  const bool close_error = std::fclose(f.release()) != 0;
  if (write_error || close_error) throw std::runtime_error(path + ": write failed");
}

std::string one_line(const std::string& comment) {
  std::string c = comment;
  std::replace(c.begin(), c.end(), '\n', ' ');
  return c;
}

}  // namespace

void write_matrix_market_vector(const std::string& path, const Eigen::VectorXd& x,
                                const std::string& comment) {
  auto f = open_for_writing(path);
  std::fprintf(f.get(), "%%%%MatrixMarket matrix array real general\n%%%s\n%ld 1\n",
               one_line(comment).c_str(), static_cast<long>(x.size()));
  for (Eigen::Index i = 0; i < x.size(); ++i) std::fprintf(f.get(), "%.17g\n", x[i]);
  finish(std::move(f), path);
}

void write_matrix_market(const std::string& path, const Eigen::MatrixXd& a, bool symmetric,
                         const std::string& comment) {
  if (symmetric && a.rows() != a.cols()) {
    throw std::invalid_argument(path + ": a symmetric Matrix Market file needs a square matrix");
  }
  auto f = open_for_writing(path);
  std::fprintf(f.get(), "%%%%MatrixMarket matrix array real %s\n%%%s\n%ld %ld\n",
               symmetric ? "symmetric" : "general", one_line(comment).c_str(),
               static_cast<long>(a.rows()), static_cast<long>(a.cols()));
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = symmetric ? j : 0; i < a.rows(); ++i) {
      std::fprintf(f.get(), "%.17g\n", a(i, j));
    }
  }
  finish(std::move(f), path);
}

}  // namespace fisherkit::solvers
