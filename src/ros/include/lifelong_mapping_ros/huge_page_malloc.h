// The nodes and offline runners ask glibc's malloc to back their memory with transparent huge
// pages (the tunable glibc.malloc.hugetlb=1, with mmap and trim thresholds that keep freed
// memory for reuse): a run keeps a likelihood field per submap and
// remakes others at every keyframe, hundreds of MB touched for the first time, and a page fault
// per 4 KB cost a quarter of an ACES run on this project's VM (docs/benchmarks.md). glibc reads
// its tunables only at start-up, so the program re-executes itself once with the tunable added.
// Results are the same bit for bit; only where memory lies changes.
#ifndef LIFELONG_MAPPING_ROS_HUGE_PAGE_MALLOC_H_
#define LIFELONG_MAPPING_ROS_HUGE_PAGE_MALLOC_H_

namespace lifelong_mapping {
namespace ros_conversions {

// Call first in main. Returns (doing nothing) when GLIBC_TUNABLES already sets
// glibc.malloc.hugetlb, when LM_HUGE_PAGE_MALLOC=0, when the kernel has transparent huge pages
// off, or when the running image is not the program itself (e.g. under valgrind); otherwise it
// does not return unless the exec fails, in which case the program goes on as it is.
void UseHugePageMalloc(char** argv);

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_HUGE_PAGE_MALLOC_H_
