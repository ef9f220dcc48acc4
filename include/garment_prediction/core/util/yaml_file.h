#pragma once
// Reading a YAML file through the file limits (size, UTF-8) and yaml-cpp, for the sources that parse YAML.

#include <string>

#include <yaml-cpp/yaml.h>

namespace gp {

/// The parsed document; throws FileError naming the file for a file that breaks the limits, does not parse or
/// nests deeper than kMaxYamlDepth.
YAML::Node loadYamlFile(const std::string& path, const std::string& what);

/// The same for text already read (`what` names it in messages).
YAML::Node parseYaml(const std::string& text, const std::string& what);

constexpr int kMaxYamlDepth = 64;

}  // namespace gp
