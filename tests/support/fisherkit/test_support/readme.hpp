#pragma once
// The README's code blocks, as tests run them verbatim.
#include <fstream>
#include <iterator>
#include <string>

namespace fisherkit::test_support {

/// The first ```<language> block after the line `heading` of README.md (heading included, e.g.
/// "## Reading the Fisher log from Python"), without its fences; "" if there is none.
inline std::string readme_code_block(const std::string& heading, const std::string& language) {
  std::ifstream in(std::string(FISHERKIT_SOURCE_DIR) + "/README.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto section = text.find(heading);
  const std::string fence = "```" + language + "\n";
  const auto start = section == std::string::npos ? section : text.find(fence, section);
  const auto end = start == std::string::npos ? start : text.find("\n```", start + fence.size());
  if (end == std::string::npos) return "";
  return text.substr(start + fence.size(), end - start - fence.size() + 1);
}

}  // namespace fisherkit::test_support
