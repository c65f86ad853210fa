#include "apps/label_manifest.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>

#include "estimation/io/csv_reader.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

std::vector<LabelShard> ReadLabelManifest(const std::string& path) {
  namespace fs = std::filesystem;
  CsvReader csv(path);
  const fs::path base = fs::path(path).parent_path();
  auto Resolve = [&](const std::string& p) {
    const fs::path f(p);
    return (f.is_absolute() ? f : base / f).lexically_normal().string();
  };
  const int intersection = csv.ColumnIndex("intersection");
  const int counts = csv.ColumnIndex("counts");
  const int flows = csv.ColumnIndex("flows");
  const int timing = csv.ColumnIndex("timing");
  const int out = csv.ColumnIndex("out");
  const int fd = csv.HasColumn("fd") ? csv.ColumnIndex("fd") : -1;
  std::vector<LabelShard> shards;
  std::map<std::string, int> out_line;
  while (csv.Next()) {
    auto Required = [&](int column) {
      const std::string v = csv.Text(column);
      if (v.empty())
        throw InputError(path, csv.line(), csv.header()[column], v,
                         "a shard needs this file");
      return Resolve(v);
    };
    LabelShard s;
    s.line = csv.line();
    s.intersection = Required(intersection);
    s.counts = Required(counts);
    s.flows = Required(flows);
    s.timing = Required(timing);
    s.out = Required(out);
    if (fd >= 0 && !csv.Text(fd).empty()) s.fd = Resolve(csv.Text(fd));
    const auto [it, inserted] = out_line.emplace(s.out, s.line);
    if (!inserted)
      throw InputError(path, s.line, "out", csv.Text(out),
                       "the output directory of the shard on line " +
                           std::to_string(it->second) +
                           " too: shards would overwrite each other");
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(s.counts, ec);
    s.counts_bytes = ec ? 0 : bytes;
    shards.push_back(std::move(s));
  }
  if (shards.empty())
    throw InputError(path, 0, "", "", "the manifest lists no shard");
  return shards;
}

std::vector<int> LargestFirst(const std::vector<LabelShard>& shards) {
  std::vector<int> order(shards.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return shards[a].counts_bytes > shards[b].counts_bytes;
  });
  return order;
}

}  // namespace d2tsc
