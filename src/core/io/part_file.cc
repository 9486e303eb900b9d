#include "lifelong_mapping/io/part_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace lifelong_mapping {
namespace io {

PartFile::~PartFile() {
  if (!committed_) std::remove(part_.c_str());
}

void PartFile::Commit() {
  if (std::rename(part_.c_str(), output_.c_str()) != 0) {
    throw std::runtime_error("cannot rename " + part_ + " to " + output_ + ": " + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace io
}  // namespace lifelong_mapping
