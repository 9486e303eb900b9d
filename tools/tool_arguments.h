// What the offline tools share in reading their command lines and config files: numbers that say
// which option they belong to when they do not parse, and YAML parameter files read strictly
// (a misspelt name is an error, not a default silently kept).
#ifndef LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_
#define LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>

namespace lifelong_mapping {
namespace tools {

// Whether -h or --help is among the arguments: the tool then prints what it does and its usage
// on stdout and exits 0, before it reads anything else.
inline bool HelpRequested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") return true;
  }
  return false;
}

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

// Whether paths `a` and `b` name one file (through links, `..` or a relative path), whether or
// not it exists yet: a tool refuses an output that is one of its inputs or another output.
inline bool SameFile(const std::string& a, const std::string& b) {
  std::error_code error;
  if (std::filesystem::equivalent(a, b, error)) return true;
  // Absolute first: weakly_canonical leaves a relative path whose first part does not exist as is.
  const std::filesystem::path ca = std::filesystem::weakly_canonical(std::filesystem::absolute(a), error);
  if (error) return a == b;
  const std::filesystem::path cb = std::filesystem::weakly_canonical(std::filesystem::absolute(b), error);
  return error ? a == b : ca == cb;
}

// local_maps_node's own parameters in config/local_maps.yaml (its topic, frames, rates, store and
// end-of-mission pruning), which an offline tool given that file has no use for.
inline const std::set<std::string>& LocalMapsNodeParameters() {
  static const std::set<std::string> names = {
      "graph_node",    "render_resolution",  "publish_period",     "scan_buffer",         "max_time_jitter",
      "uncertainty_color_max",
      "map_frame",     "base_frame",         "tf_wait",            "session",             "store",
      "save_on_shutdown", "store_place_radius", "store_place_heading", "prune_at_end",     "prune_epsilon_q_pct",
      "prune_gain",    "prune_penalty",      "prune_lambda",       "prune_sort_by_cost",  "prune_unreachable_uncertainty",
      "optimize_service", "final_graph_wait", "autosave_period", "newest_evidence"};
  return names;
}

// What is wrong with the command-line option `arg`, given the options that take a value: "" when it
// is one of them and a value follows it, else "unknown argument ARG" or "missing value after ARG"
// (an unknown last option is called unknown, not short of a value).
inline std::string OptionProblem(const std::string& arg, const std::set<std::string>& with_value, bool value_follows) {
  if (with_value.count(arg) == 0) return "unknown argument " + arg;
  if (!value_follows) return "missing value after " + arg;
  return "";
}

// Reads the `name: number|boolean` pairs of a YAML file and hands each to `apply`, which returns
// false for a name it does not know. Names in `skipped` (a node's own parameters, of any type)
// are passed over when `apply` does not take them; any other name `apply` refuses, or whose
// value is not a finite number or a boolean, is an error: std::runtime_error naming the file and the
// parameter (a misspelt name is never silently ignored).
inline void LoadConfig(const std::string& path, const std::function<bool(const std::string&, double)>& apply,
                       const std::set<std::string>& skipped = {}) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("cannot read config " + path + ": no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("cannot read config " + path + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("config " + path + " is not a map of parameters");
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    const bool skippable = skipped.count(name) > 0;
    double value = 0.0;
    try {
      const std::string text = entry.second.IsScalar() ? entry.second.as<std::string>() : std::string();
      value = text == "true" || text == "false" ? (text == "true" ? 1.0 : 0.0) : entry.second.as<double>();
    } catch (const YAML::Exception&) {
      if (skippable) continue;  // a frame or topic name
      throw std::runtime_error("config " + path + ": parameter '" + name + "' is not a number or boolean");
    }
    if (!std::isfinite(value)) throw std::runtime_error("config " + path + ": parameter '" + name + "' must be a finite number");
    if (!apply(name, value) && !skippable) {
      throw std::runtime_error("config " + path + ": unknown parameter '" + name + "'");
    }
  }
}

}  // namespace tools
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TOOLS_TOOL_ARGUMENTS_H_
