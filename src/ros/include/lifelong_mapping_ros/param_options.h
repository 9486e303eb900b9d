// Reads an options struct's named parameters (a core option table: names and a setter) from a
// node handle's namespace, whatever type the YAML gave them: double, bool or int. Names that are
// not set keep the struct's defaults; a name set to anything else (a string, a list) or to .nan or
// .inf is refused with std::invalid_argument naming it.
#ifndef LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_
#define LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_

#include <ros/node_handle.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace lifelong_mapping {
namespace ros_conversions {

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
      throw std::invalid_argument("parameter " + nh.resolveName(name) + " must be a number or a boolean");
    }
  }
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_PARAM_OPTIONS_H_
