#include "lifelong_mapping/io/relations.h"

#include <cerrno>
#include <cstring>
#include <fstream>

namespace lifelong_mapping {
namespace io {

std::vector<Relation> ReadRelations(const std::string& path) {
  RequireNotDirectory(path);
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  std::vector<Relation> relations;
  std::string line;
  size_t line_number = 0;
  static const char* const kNames[] = {"t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"};
  while (std::getline(in, line)) {
    ++line_number;
    const auto fields = SplitFields(line);
    if (fields.empty() || fields[0].front() == '#') continue;
    if (fields.size() != 8) {
      throw ParseError(path, line_number, "relation: expected 8 fields (t1 t2 x y z roll pitch yaw), got " +
                                              std::to_string(fields.size()));
    }
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = ParseDouble(fields[i], path, line_number, std::string("relation: ") + kNames[i]);
    Relation relation;
    relation.t1 = v[0];
    relation.t2 = v[1];
    relation.relative = geometry::Pose2(v[2], v[3], v[7]);
    relations.push_back(relation);
  }
  return relations;
}

}  // namespace io
}  // namespace lifelong_mapping
