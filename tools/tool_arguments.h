// What the offline tools share in reading their command lines and config files: numbers that say
// which option they belong to when they do not parse, and YAML parameter files read strictly
// (a misspelt name is an error, not a default silently kept).
#ifndef LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_
#define LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>

namespace lifelong_mapping {
namespace tools {

// `text` as a finite number, the whole of it; else std::invalid_argument naming `option`.
inline double ParseNumber(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) {
    throw std::invalid_argument(option + " expects a number, got '" + text + "'");
  }
  return value;
}

// `text` as a whole number in [min, max]; else std::invalid_argument naming `option`.
inline long ParseInteger(const std::string& option, const std::string& text, long min, long max = 1000000000L) {
  const double value = ParseNumber(option, text);
  if (value != std::floor(value) || value < static_cast<double>(min) || value > static_cast<double>(max)) {
    throw std::invalid_argument(option + " expects a whole number from " + std::to_string(min) + " to " +
                                std::to_string(max) + ", got '" + text + "'");
  }
  return static_cast<long>(value);
}

// Reads the `name: number|boolean` pairs of a YAML file and hands each to `apply`, which returns
// false for a name it does not know: an error, unless `node_keys_allowed` (config/local_maps.yaml
// also holds the node's own parameters, topics and frames, which an offline run has no use for).
// Throws std::runtime_error naming the file and the parameter.
inline void LoadConfig(const std::string& path, const std::function<bool(const std::string&, double)>& apply,
                       bool node_keys_allowed) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("cannot read config " + path + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("config " + path + " is not a map of parameters");
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    double value = 0.0;
    try {
      const std::string text = entry.second.IsScalar() ? entry.second.as<std::string>() : std::string();
      value = text == "true" || text == "false" ? (text == "true" ? 1.0 : 0.0) : entry.second.as<double>();
    } catch (const YAML::Exception&) {
      if (node_keys_allowed) continue;  // a frame or topic name
      throw std::runtime_error("config " + path + ": parameter '" + name + "' is not a number or boolean");
    }
    if (!apply(name, value) && !node_keys_allowed) {
      throw std::runtime_error("config " + path + ": unknown parameter '" + name + "'");
    }
  }
}

}  // namespace tools
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_
