#include "garment_prediction/core/util/yaml_file.h"

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"

namespace gp {

namespace {
/// yaml-cpp parses nested collections recursively: thousands of '[' overflow its stack before it complains.
/// Flow and block nesting are bounded here by a scan that ignores quoted text and comments.
void checkDepth(const std::string& text, const std::string& what) {
  int depth = 0, worst = 0;
  char quote = 0;
  bool comment = false;
  size_t indent = 0, line_start = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      comment = false;
      line_start = i + 1;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '#') comment = true;
    else if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') worst = std::max(worst, ++depth);
    else if (c == ']' || c == '}') --depth;
    if (i == line_start) {
      indent = 0;
      while (line_start + indent < text.size() && (text[line_start + indent] == ' ' || text[line_start + indent] == '-')) {
        ++indent;
      }
      worst = std::max(worst, depth + static_cast<int>(indent / 2));
    }
    if (worst > kMaxYamlDepth) {
      throw FileError(what + ": nested deeper than " + std::to_string(kMaxYamlDepth) + " levels");
    }
  }
}
}  // namespace

YAML::Node parseYaml(const std::string& text, const std::string& what) {
  checkDepth(text, what);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FileError(what + ": not valid YAML: " + e.what());
  }
}

YAML::Node loadYamlFile(const std::string& path, const std::string& what) {
  return parseYaml(readTextFile(path, kMaxYamlBytes, what), path);
}

}  // namespace gp
