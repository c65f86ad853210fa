// A libFuzzer-compatible driver for compilers without libFuzzer (GCC): runs
// the target on every file of the corpus directories, then on -runs=N
// mutations of them (byte flips, insertions and deletions, the characters
// CSV and JSON treat specially, duplicated, dropped and swapped lines,
// splices of two inputs), all from -seed=S so a failure replays. Under
// -fsanitize=address,undefined this is the bounded fuzz run of the test
// suite; clang builds link libFuzzer instead (experiments/fuzz.sh).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size);

namespace {

int Run(const std::string& s) {
  return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()),
                                s.size());
}

std::string Mutate(std::string s, const std::vector<std::string>& corpus,
                   std::mt19937_64& rng) {
  static const char kSpecial[] = ",\"\n\r#{}[]:-.0123456789eE\t \xEF\xBB\xBF";
  auto pick = [&](size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng);
  };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits; ++e) {
    switch (pick(8)) {
      case 0:  // flip a byte
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1 << pick(8));
        break;
      case 1:  // insert a special character
        s.insert(s.begin() + pick(s.size() + 1),
                 kSpecial[pick(sizeof kSpecial - 1)]);
        break;
      case 2: {  // delete a range
        if (s.empty()) break;
        const size_t a = pick(s.size());
        s.erase(a, 1 + pick(std::min<size_t>(16, s.size() - a)));
        break;
      }
      case 3: {  // duplicate a line
        const size_t a = s.rfind('\n', pick(s.size() + 1));
        const size_t start = a == std::string::npos ? 0 : a + 1;
        const size_t end = s.find('\n', start);
        s.insert(start, s.substr(start, end - start) + "\n");
        break;
      }
      case 4: {  // drop a line
        const size_t start = s.find('\n', pick(s.size() + 1));
        if (start == std::string::npos) break;
        const size_t end = s.find('\n', start + 1);
        s.erase(start,
                end == std::string::npos ? std::string::npos : end - start);
        break;
      }
      case 5: {  // splice with another input
        const std::string& o = corpus[pick(corpus.size())];
        s = s.substr(0, pick(s.size() + 1)) + o.substr(pick(o.size() + 1));
        break;
      }
      case 6:  // a large number
        s.insert(pick(s.size() + 1), pick(2) ? "1e308" : "99999999999");
        break;
      default:  // truncate
        s.resize(pick(s.size() + 1));
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-runs=", 0) == 0) {
      runs = std::atol(a.c_str() + 6);
    } else if (a.rfind("-seed=", 0) == 0) {
      seed = std::strtoull(a.c_str() + 6, nullptr, 10);
    } else {
      const std::filesystem::path p(a);
      std::vector<std::filesystem::path> files;
      if (!std::filesystem::exists(p)) {
        std::fprintf(stderr, "fuzz driver: no such corpus: %s\n", a.c_str());
        return 2;
      }
      if (std::filesystem::is_directory(p)) {
        for (const auto& e : std::filesystem::directory_iterator(p))
          if (e.is_regular_file()) files.push_back(e.path());
      } else {
        files.push_back(p);
      }
      std::sort(files.begin(), files.end());  // a fixed order for -seed
      for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        std::stringstream s;
        s << in.rdbuf();
        corpus.push_back(s.str());
      }
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "usage: %s [-runs=N] [-seed=S] CORPUS_DIR...\n",
                 argv[0]);
    return 2;
  }
  for (const std::string& c : corpus) Run(c);
  std::mt19937_64 rng(seed);
  for (long r = 0; r < runs; ++r) {
    const std::string& base = corpus[rng() % corpus.size()];
    Run(Mutate(base, corpus, rng));
  }
  std::printf(
      "fuzz driver: %zu corpus inputs and %ld mutations, seed %llu: "
      "no finding\n",
      corpus.size(), runs, static_cast<unsigned long long>(seed));
  return 0;
}
