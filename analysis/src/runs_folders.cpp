#include <algorithm>
#include <cctype>
#include <fstream>
#include <string>
#include <system_error>

#include "fisherkit/analysis/errors.hpp"
#include "fisherkit/analysis/runs.hpp"

namespace fisherkit::analysis {
namespace {

namespace fs = std::filesystem;

// Natural order: runs of digits compare as numbers, so seed-2 sorts before seed-10.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::string x = a.substr(i, ie - i), y = b.substr(j, je - j);
      x.erase(0, std::min(x.find_first_not_of('0'), x.size()));
      y.erase(0, std::min(y.find_first_not_of('0'), y.size()));
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

// A run folder with at least one finished episode (a run that has not finished one has nothing
// to analyse yet).
bool is_run(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_regular_file(folder / "config.json", ec)) return false;
  std::ifstream in(folder / "episodes.csv");
  std::string header, row;
  return std::getline(in, header) && std::getline(in, row) && !row.empty();
}

void collect(const fs::path& folder, std::vector<fs::path>& out, int depth) {
  if (depth > 8) return;
  std::error_code ec;
  std::vector<fs::path> children;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const auto name = it->path().filename().string();
    if (!name.empty() && name[0] != '.' && it->is_directory(ec)) children.push_back(it->path());
  }
  std::sort(children.begin(), children.end(), [](const fs::path& a, const fs::path& b) {
    return natural_less(a.filename().string(), b.filename().string());
  });
  for (const auto& c : children) {
    if (is_run(c))
      out.push_back(c);
    else
      collect(c, out, depth + 1);
  }
}

}  // namespace

std::vector<fs::path> find_run_folders(const fs::path& root) {
  std::error_code ec;
  if (fs::exists(root / "config.json", ec)) return {root};
  std::vector<fs::path> out;
  if (fs::is_directory(root, ec)) collect(root, out, 0);
  return out;
}

std::vector<fs::path> expand_run_folders(const std::vector<fs::path>& arguments) {
  std::vector<fs::path> out;
  for (const auto& a : arguments) {
    std::error_code ec;
    if (!fs::is_directory(a, ec) || fs::exists(a / "config.json", ec)) {
      out.push_back(a);  // read_run names what is wrong with it
      continue;
    }
    const auto found = find_run_folders(a);
    if (found.empty()) {
      throw InputError(a.string() +
                       ": neither a run folder (no config.json) nor a folder holding run folders "
                       "(config.json and episodes.csv)");
    }
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

}  // namespace fisherkit::analysis
