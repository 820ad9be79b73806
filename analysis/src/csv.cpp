#include "fisherkit/analysis/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "fisherkit/analysis/errors.hpp"

namespace fisherkit::analysis {
namespace {

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    if (comma == std::string::npos) {
      fields.push_back(trim(std::string_view(line).substr(start)));
      return fields;
    }
    fields.push_back(trim(std::string_view(line).substr(start, comma - start)));
    start = comma + 1;
  }
}

// True when `s` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing above
// U+10FFFF): text that goes into summary.json must be, or the JSON writer throws.
bool valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t follow = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the range of the first continuation byte
    if (c >= 0xC2 && c <= 0xDF) {
      follow = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      follow = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      follow = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return false;
    }
    if (s.size() - i <= follow) return false;
    for (std::size_t k = 1; k <= follow; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF)) return false;
    }
    i += follow + 1;
  }
  return true;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& file,
                        const std::vector<std::string>& required_columns) {
  CsvTable table;
  table.file_ = file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file.string() + ": no such file");
  }
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be opened for reading");
  std::string line;
  std::size_t line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (trim(line).empty()) continue;
    if (!valid_utf8(line)) {
      throw InputError(file.string() + ":" + std::to_string(line_number) +
                       ": not UTF-8 text (a byte sequence no UTF-8 text holds)");
    }
    if (line.find('"') != std::string::npos) {
      throw InputError(file.string() + ":" + std::to_string(line_number) +
                       ": quoted fields are not supported");
    }
    auto fields = split(line);
    if (!have_header) {
      std::set<std::string> seen;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty()) {
          throw InputError(file.string() + ":" + std::to_string(line_number) + ": header column " +
                           std::to_string(i + 1) + " has no name");
        }
        if (!seen.insert(fields[i]).second) {
          throw InputError(file.string() + ":" + std::to_string(line_number) +
                           ": duplicate header column '" + fields[i] + "'");
        }
      }
      table.header_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw InputError(file.string() + ":" + std::to_string(line_number) + ": expected " +
                       std::to_string(table.header_.size()) + " fields as in the header, found " +
                       std::to_string(fields.size()));
    }
    table.rows_.push_back(std::move(fields));
    table.lines_.push_back(line_number);
  }
  if (in.bad()) throw InputError(file.string() + ": read error");
  if (!have_header) throw InputError(file.string() + ": empty file (no header line)");
  for (const auto& name : required_columns) {
    if (!table.has_column(name)) {
      throw InputError(file.string() + ": missing column '" + name +
                       "' (header: " + joined(table.header_) + ")");
    }
  }
  if (table.rows_.empty()) throw InputError(file.string() + ": no data rows after the header");
  return table;
}

bool CsvTable::has_column(std::string_view name) const {
  for (const auto& h : header_) {
    if (h == name) return true;
  }
  return false;
}

std::size_t CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  throw InputError(file_.string() + ": missing column '" + std::string(name) +
                   "' (header: " + joined(header_) + ")");
}

const std::string& CsvTable::text(std::size_t row, std::size_t column) const {
  return rows_.at(row).at(column);
}

double CsvTable::number(std::size_t row, std::size_t column) const {
  const std::string& field = text(row, column);
  double value = 0.0;
  const char* begin = field.data();
  const char* end = field.data() + field.size();
  // from_chars rejects a leading '+', which %g never writes but a person editing a file might.
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, err] = std::from_chars(begin, end, value);
  if (field.empty() || err != std::errc() || ptr != end) {
    if (err == std::errc::result_out_of_range && ptr == end) {
      // Subnormal underflow or overflow: strtod's answer (0 or ±inf) is the honest value.
      return std::strtod(field.c_str(), nullptr);
    }
    throw InputError(file_.string() + ":" + std::to_string(line(row)) + ": column '" +
                     header_.at(column) +
                     "': " + (field.empty() ? std::string("empty field") : "'" + field + "'") +
                     " is not a number");
  }
  return value;
}

std::int64_t CsvTable::integer(std::size_t row, std::size_t column) const {
  const double value = number(row, column);
  if (!std::isfinite(value) || value != std::floor(value) || std::fabs(value) > 9.0e15) {
    throw InputError(file_.string() + ":" + std::to_string(line(row)) + ": column '" +
                     header_.at(column) + "': '" + text(row, column) + "' is not an integer");
  }
  return static_cast<std::int64_t>(value);
}

std::vector<double> CsvTable::numbers(std::string_view name) const {
  const std::size_t c = column(name);
  std::vector<double> values;
  values.reserve(rows_.size());
  for (std::size_t r = 0; r < rows_.size(); ++r) values.push_back(number(r, c));
  return values;
}

}  // namespace fisherkit::analysis
