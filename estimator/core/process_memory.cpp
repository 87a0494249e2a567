#include "estimator/core/process_memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

namespace omnilivo {

int64_t residentSetBytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (f == nullptr) return -1;
  long long size_pages = 0, resident_pages = 0;
  const int n = std::fscanf(f, "%lld %lld", &size_pages, &resident_pages);
  std::fclose(f);
  const long page = sysconf(_SC_PAGESIZE);
  if (n != 2 || page <= 0) return -1;
  return static_cast<int64_t>(resident_pages) * page;
}

int64_t peakResidentSetBytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return -1;
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;  // Linux: kilobytes
}

}  // namespace omnilivo
