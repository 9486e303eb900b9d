// A node's private parameters, read strictly. roscpp's NodeHandle::param keeps the default when a
// value has the wrong type and never hears of a misspelt name; here a value of the wrong type
// stops the node with the parameter's name, and so, once the node has read every name it knows,
// does any other name in its namespace (`sigma_mn` for `sigma_min`). A name that is not set is
// written back with the value the node takes for it, as dynamic_reconfigure does, so that
// `rosparam get /slam_graph_node` shows every value of the node's own that it runs with (a core
// option table's, ReadOptions, come from config/*.yaml and are not written back).
#ifndef LIFELONG_MAPPING_ROS_NODE_PARAMETERS_H_
#define LIFELONG_MAPPING_ROS_NODE_PARAMETERS_H_

#include <ros/node_handle.h>
#include <ros/param.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping_ros/param_options.h"

namespace lifelong_mapping {
namespace ros_conversions {

// The bounds of the nodes' durations (GetSeconds): a period or a wait, and a scan's TF wait.
constexpr double kMaxPeriodSeconds = 3600.0;
constexpr double kMaxTfWaitSeconds = 60.0;

class NodeParameters {
 public:
  // `write_back`: false for a look at another node's namespace, which must stay as that node left it.
  explicit NodeParameters(const ros::NodeHandle& private_nh, bool write_back = true)
      : nh_(private_nh), write_back_(write_back) {}

  // The value of ~name, or `fallback` when it is not set (and then ~name is set to it). A double accepts an integer value and
  // must be finite (no parameter of these nodes means anything at .nan or .inf); otherwise the
  // type must match (a string for a std::string, true/false for a bool).
  template <typename T>
  T Get(const std::string& name, const T& fallback) {
    known_.insert(name);
    if (!nh_.hasParam(name)) {
      if (write_back_) nh_.setParam(name, fallback);
      return fallback;
    }
    T value;
    if (nh_.getParam(name, value)) {
      if constexpr (std::is_same_v<T, double>) {
        if (!std::isfinite(value)) throw std::invalid_argument("parameter " + nh_.resolveName(name) + " must be a finite number");
      }
      return value;
    }
    if constexpr (std::is_same_v<T, double>) {
      int integer = 0;
      if (nh_.getParam(name, integer)) return static_cast<double>(integer);
    }
    throw std::invalid_argument("parameter " + nh_.resolveName(name) + " must be " + TypeName<T>() + WhatWasGiven(nh_, name));
  }
  template <typename T>
  void Get(const std::string& name, T* value) {
    *value = Get(name, *value);
  }
  // A duration in seconds, in [0, max]: roscpp's Duration and WallDuration throw beyond about
  // 2.1e9 s (a "wait for ever" of 1e10), inside a timer or callback where nothing catches it.
  double GetSeconds(const std::string& name, double fallback, double max) {
    const double value = Get(name, fallback);
    if (!(value >= 0.0 && value <= max)) {
      throw std::invalid_argument("parameter " + nh_.resolveName(name) + " must lie in [0, " + FormatSeconds(max) + "] s");
    }
    return value;
  }
  // A grid resolution in m per cell, at least grid::kMinResolution.
  double GetResolution(const std::string& name, double fallback) {
    const double value = Get(name, fallback);
    if (!(value >= grid::kMinResolution)) {
      throw std::invalid_argument("parameter " + nh_.resolveName(name) + " must be at least " +
                                  FormatSeconds(grid::kMinResolution) + " m (a grid cell's side)");
    }
    return value;
  }
  // A core option table's names (ReadParams).
  template <typename Set>
  void ReadOptions(const std::vector<std::string>& names, Set set) {
    known_.insert(names.begin(), names.end());
    ReadParams(nh_, names, set);
  }
  // A name the node reads later (at each service call), so that it is not taken for a misspelt one.
  void Declare(const std::string& name) { known_.insert(name); }
  // A name an earlier release read: still refused by RejectUnknown, with `hint` (what replaced it).
  void Renamed(const std::string& old_name, const std::string& hint) { renamed_[old_name] = hint; }

  // Throws std::invalid_argument naming every parameter of the namespace the node never asked
  // for. Call it once every name is read or declared.
  void RejectUnknown() const {
    std::vector<std::string> all;
    if (!ros::param::getParamNames(all)) return;  // no master answer: nothing to check against
    const std::string prefix = nh_.getNamespace() + "/";
    std::set<std::string> unknown;  // the first part of each name below the namespace
    for (const std::string& full : all) {
      if (full.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string name = full.substr(prefix.size(), full.find('/', prefix.size()) - prefix.size());
      if (known_.count(name) == 0) unknown.insert(name);
    }
    if (unknown.empty()) return;
    std::string list;
    for (const std::string& name : unknown) {
      const auto renamed = renamed_.find(name);
      list += (list.empty() ? " " : ", ") + name + (renamed == renamed_.end() ? "" : " (renamed: " + renamed->second + ")");
    }
    throw std::invalid_argument("unknown parameter(s) in " + nh_.getNamespace() + ":" + list +
                                " (misspelt? the node's parameters are in its config/*.yaml and launch file)");
  }

 private:
  template <typename T>
  static const char* TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "true or false";
    if constexpr (std::is_same_v<T, int>) return "a whole number";
    if constexpr (std::is_same_v<T, double>) return "a number";
    return "a string";
  }

  static std::string FormatSeconds(double seconds) {
    std::string text = std::to_string(seconds);
    text.erase(text.find_last_not_of('0') + 1);
    if (!text.empty() && text.back() == '.') text.pop_back();
    return text;
  }

  ros::NodeHandle nh_;
  bool write_back_;
  std::set<std::string> known_;
  std::map<std::string, std::string> renamed_;  // old name -> what replaced it
};

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_NODE_PARAMETERS_H_
