// An output file written whole or not at all: the writer writes path() (OUTPUT.part, beside the
// output, so the rename stays on one file system), and Commit() renames it to OUTPUT. Until then
// OUTPUT keeps whatever it held before; a PartFile destroyed uncommitted (an error, an exception
// unwinding) removes its part, so a failure midway leaves no truncated file under either name.
#ifndef LIFELONG_MAPPING_IO_PART_FILE_H_
#define LIFELONG_MAPPING_IO_PART_FILE_H_

#include <string>
#include <utility>

namespace lifelong_mapping {
namespace io {

class PartFile {
 public:
  explicit PartFile(std::string output) : output_(std::move(output)), part_(output_ + ".part") {}
  ~PartFile();
  PartFile(const PartFile&) = delete;
  PartFile& operator=(const PartFile&) = delete;

  // Where to write.
  const std::string& path() const { return part_; }
  // Renames path() to the output (replacing it). Throws std::runtime_error saying why it could not.
  void Commit();

 private:
  std::string output_, part_;
  bool committed_ = false;
};

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_PART_FILE_H_
