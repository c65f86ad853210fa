// experiments/peer/defaults.py, the NumPy peer's copy of infer's sampler
// defaults (issue 19's peer benchmark), against the C++ defaults: a peer
// whose defaults drift from mh_sampler.h benchmarks other work than infer
// does, and its posterior means would not show it (the early look changes
// the time, not the posterior).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/inference/copula_proposal_options.h"
#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/mh_sampler.h"

namespace d2tsc {
namespace {

// NAME = number and A, B = number, number lines; other lines (derived
// constants, imports, the docstring) are left alone.
std::map<std::string, double> NumberConstants(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  const std::regex line(R"(^([A-Z][A-Z0-9_]*(?:, *[A-Z][A-Z0-9_]*)*) *= *)"
                        R"(([-+0-9.eE]+(?:, *[-+0-9.eE]+)*) *(#.*)?$)");
  std::map<std::string, double> out;
  for (std::string text; std::getline(in, text);) {
    std::smatch m;
    if (!std::regex_match(text, m, line)) continue;
    std::vector<std::string> names, values;
    std::stringstream n(m[1].str()), v(m[2].str());
    for (std::string s; std::getline(n, s, ',');)
      names.push_back(s.substr(s.find_first_not_of(' ')));
    for (std::string s; std::getline(v, s, ',');) values.push_back(s);
    EXPECT_EQ(names.size(), values.size()) << text;
    for (size_t i = 0; i < names.size() && i < values.size(); ++i)
      out[names[i]] = std::stod(values[i]);
  }
  return out;
}

TEST(PeerDefaults, EveryNumberOfThePeerIsInfersDefault) {
  const char* source = std::getenv("D2TSC_SOURCE_DIR");
  ASSERT_NE(source, nullptr);
  const SamplerOptions s;
  const CopulaProposalOptions& c = s.copula_proposal;
  const LaneCycleFitOptions f;
  const std::map<std::string, double> cpp = {
      {"CHAINS", s.chains},
      {"ITERATIONS", s.iterations},
      {"ROUNDS", s.copula_rounds},
      {"WARMUP_FRACTION", s.copula_warmup_fraction},
      {"LAPLACE_INDEPENDENCE", s.laplace_independence_probability},
      {"LAPLACE_INFLATION", s.laplace_inflation},
      {"LAPLACE_BURN", kLaplaceRoundBurnIn},
      {"GLOBAL", s.global_proposal_probability},
      {"COPULA_INDEPENDENCE", s.copula_independence_probability},
      {"RERUN_INDEPENDENCE", s.copula_rerun_independence_probability},
      {"COPULA_GLOBAL", s.copula_global_probability},
      {"WARM_INDEPENDENCE", kWarmUpCopulaIndependence},
      {"WARM_GLOBAL", kWarmUpCopulaGlobal},
      {"INFLATION", c.inflation},
      {"TAIL_SLOPE", c.tail_slope_factor},
      {"OUTER", c.outer_score},
      {"KNOTS", c.knots},
      {"WIDE_SHARE", c.wide_share},
      {"WIDE_FACTOR", c.wide_factor},
      {"RETRIES", s.copula_retries},
      {"RETRY_FACTOR", s.copula_retry_factor},
      {"EARLY_KEPT", s.copula_early_kept},
      {"RHAT_THRESHOLD", f.rhat_threshold},
      {"MIN_ESS", f.min_ess},
      {"LOG_SQRT_2PI", 0.5 * std::log(2.0 * std::numbers::pi)},
  };
  const std::map<std::string, double> peer =
      NumberConstants(std::string(source) + "/experiments/peer/defaults.py");
  for (const auto& [name, value] : peer) {
    const auto it = cpp.find(name);
    if (it == cpp.end()) {
      ADD_FAILURE() << "defaults.py's " << name << " = " << value
                    << " has no C++ default in this test's table";
      continue;
    }
    EXPECT_NEAR(value, it->second, 1e-12 * (1.0 + std::abs(it->second)))
        << name;
  }
  for (const auto& [name, value] : cpp)
    EXPECT_EQ(peer.count(name), 1u) << name << " is missing from defaults.py";
}

// The parser itself: a changed number and a tuple line are read as such.
TEST(PeerDefaults, TheParserReadsNumbersAndTuples) {
  const std::string path = ::testing::TempDir() + "/peer_defaults.py";
  std::ofstream(path) << "\"\"\"doc = 1\"\"\"\nimport math\nA = 4\n"
                         "B_2, C = 0.97, 1e-3  # why\nD = A * 2\n"
                         "E = 2.38 / math.sqrt(3.0)\n";
  const std::map<std::string, double> got = NumberConstants(path);
  const std::map<std::string, double> want = {
      {"A", 4.0}, {"B_2", 0.97}, {"C", 1e-3}};
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace d2tsc
