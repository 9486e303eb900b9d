// The parameters of the adaptive local maps by name (config/local_maps.yaml): one table for the
// node's ROS parameters, the offline tools' --lm-set flags and the test of the YAML defaults.
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAPS_OPTIONS_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAPS_OPTIONS_H_

#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/adaptive_local_maps.h"

namespace lifelong_mapping {
namespace local_maps {

// SetOption returns false for an unknown name.
bool SetOption(const std::string& name, double value, AdaptiveLocalMapsOptions* options);
double GetOption(const std::string& name, const AdaptiveLocalMapsOptions& options);
std::vector<std::string> OptionNames();
// "" or what is wrong (non-positive sizes, a resolution coarser than the map, ...).
std::string ValidateOptions(const AdaptiveLocalMapsOptions& options);

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAPS_OPTIONS_H_
