// LabelManifest: the shards of a batch of `d2tsc label`, one intersection-day
// each, read from a CSV with the header (any column order)
//   intersection,counts,flows,timing,out[,fd]
// Relative paths are relative to the manifest's directory. Every row is one
// shard; an empty required field, a missing column or two shards with the
// same output directory is an InputError naming file, line and column.
#ifndef D2TSC_APPS_LABEL_MANIFEST_H_
#define D2TSC_APPS_LABEL_MANIFEST_H_

#include <cstdint>
#include <string>
#include <vector>

namespace d2tsc {

struct LabelShard {
  int line = 0;  // in the manifest
  std::string intersection, counts, flows, timing, out;
  std::string fd;  // empty: none
  // Size of the counts file, bytes (0 when it cannot be read): the shard's
  // expected work, for scheduling large shards first.
  std::uintmax_t counts_bytes = 0;
};

std::vector<LabelShard> ReadLabelManifest(const std::string& path);

// Shard indices, largest counts file first (ties by manifest order): the
// order in which every process hands them out.
std::vector<int> LargestFirst(const std::vector<LabelShard>& shards);

}  // namespace d2tsc

#endif  // D2TSC_APPS_LABEL_MANIFEST_H_
