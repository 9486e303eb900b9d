// A table from parameter names to the fields of an options struct, so that one list serves the
// YAML configs, the ROS parameters of the nodes, the --set flags of the tools and the test that
// checks the YAML defaults against the code. Every value passes as a double (booleans 0/1); one
// the field cannot hold exactly (0.5 for a boolean, 2.5 or 3e9 for an int) is refused, naming it.
#ifndef LIFELONG_MAPPING_COMMON_OPTION_TABLE_H_
#define LIFELONG_MAPPING_COMMON_OPTION_TABLE_H_

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace lifelong_mapping {
namespace common {

template <typename Options>
class OptionTable {
 public:
  using Accessor = std::function<void(Options*, double*, bool set)>;

  // From a function returning a reference to the field, e.g. [](Options& o) -> auto& { return o.a.b; }.
  template <typename Ref>
  static Accessor Of(Ref ref) {
    return [ref](Options* o, double* v, bool set) {
      auto& field = ref(*o);
      using T = std::remove_reference_t<decltype(field)>;
      if (set) {
        field = Checked<T>(*v);
      } else {
        *v = static_cast<double>(field);
      }
    };
  }
  template <typename T>
  static Accessor Field(T Options::*member) {
    return Of([member](Options& o) -> T& { return o.*member; });
  }
  template <typename T, typename S>
  static Accessor Nested(S Options::*outer, T S::*member) {
    return Of([outer, member](Options& o) -> T& { return (o.*outer).*member; });
  }

  explicit OptionTable(std::map<std::string, Accessor> entries) : entries_(std::move(entries)) {}

  // false for an unknown name. Throws std::invalid_argument naming the parameter for a value its
  // field cannot hold: a boolean other than 0 or 1, an integer with a fraction or out of range.
  bool Set(const std::string& name, double value, Options* options) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) return false;
    try {
      it->second(options, &value, true);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(name + " " + e.what());
    }
    return true;
  }
  // 0 for an unknown name.
  double Get(const std::string& name, const Options& options) const {
    double value = 0.0;
    Options copy = options;
    auto it = entries_.find(name);
    if (it != entries_.end()) it->second(&copy, &value, false);
    return value;
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& entry : entries_) names.push_back(entry.first);
    return names;
  }

 private:
  template <typename T>
  static T Checked(double v) {
    if constexpr (std::is_same_v<T, bool>) {
      if (v != 0.0 && v != 1.0) throw std::invalid_argument("is a boolean: 0 or 1 (false or true), not " + std::to_string(v));
      return v == 1.0;
    } else if constexpr (std::is_integral_v<T>) {
      // The bounds as doubles: the largest of a 64-bit type rounds up, hence the strict < there.
      if (!(v >= static_cast<double>(std::numeric_limits<T>::min()) && v < static_cast<double>(std::numeric_limits<T>::max()) + 1.0) ||
          v != std::floor(v)) {
        throw std::invalid_argument("is an integer (from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
                                    std::to_string(std::numeric_limits<T>::max()) + "), not " + std::to_string(v));
      }
      return static_cast<T>(v);
    } else {
      return static_cast<T>(v);
    }
  }

  std::map<std::string, Accessor> entries_;
};

}  // namespace common
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_COMMON_OPTION_TABLE_H_
