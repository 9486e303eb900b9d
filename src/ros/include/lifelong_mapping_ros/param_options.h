// Reads an options struct's named parameters (a core option table: names and a setter) from a
// node handle's namespace, whatever type the YAML gave them: double, bool or int. Names that are
// not set keep the struct's defaults; a name set to anything else (a string, a list) or to .nan or
// .inf is refused with std::invalid_argument naming it.
#ifndef LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_
#define LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_

#include <ros/node_handle.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace lifelong_mapping {
namespace ros_conversions {

// For a refusal: " (given the text \"...\")" when ~name holds a string (with a hint when the
// text is a number that YAML 1.1 read as text, such as 1e-4), " (given ...)" naming the type else.
inline std::string WhatWasGiven(const ros::NodeHandle& nh, const std::string& name) {
  std::string text;
  if (nh.getParam(name, text)) {
    char* end = nullptr;
    std::strtod(text.c_str(), &end);
    const bool numeric = !text.empty() && end != nullptr && *end == '\0';
    const bool exponent_without_dot = text.find_first_of("eE") != std::string::npos && text.find('.') == std::string::npos;
    return " (given the text \"" + text + "\"" +
           (numeric && exponent_without_dot ? "; YAML 1.1 reads a number without a dot, such as 1e-4, as text: write 1.0e-4"
                                            : numeric ? "; quoted: write it without quotes" : "") + ")";
  }
  bool flag = false;
  if (nh.getParam(name, flag)) return std::string(" (given ") + (flag ? "true" : "false") + ")";
  double number = 0.0;
  int integer = 0;
  if (nh.getParam(name, number) || nh.getParam(name, integer)) return " (given a number)";
  return " (given a list or a dictionary)";
}

// `set(name, value)` stores one value (as the option tables' SetOption does).
template <typename Set>
void ReadParams(const ros::NodeHandle& nh, const std::vector<std::string>& names, Set set) {
  for (const std::string& name : names) {
    double value = 0.0;
    bool flag = false;
    int integer = 0;
    if (nh.getParam(name, value)) {
      if (!std::isfinite(value)) throw std::invalid_argument("parameter " + nh.resolveName(name) + " must be a finite number");
      set(name, value);
    } else if (nh.getParam(name, flag)) {
      set(name, flag ? 1.0 : 0.0);
    } else if (nh.getParam(name, integer)) {
      set(name, static_cast<double>(integer));
    } else if (nh.hasParam(name)) {
      throw std::invalid_argument("parameter " + nh.resolveName(name) + " must be a number or a boolean" + WhatWasGiven(nh, name));
    }
  }
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_
