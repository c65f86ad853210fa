#include "apps/shard_schedule.h"

#include <sstream>
#include <stdexcept>

namespace d2tsc {
namespace {

std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

const char* ShardOutcome::StatusName(Status status) {
  switch (status) {
    case Status::kDone:
      return "done";
    case Status::kSkipped:
      return "skipped";
    case Status::kFailed:
      return "failed";
  }
  return "?";
}

std::string ShardOutcome::Serialize() const {
  std::ostringstream s;
  s.precision(17);
  s << shard << '\t' << static_cast<int>(status) << '\t' << exit_code << '\t'
    << rank << '\t' << seconds << '\t' << rows_read << '\t' << rows_kept << '\t'
    << rows_rejected << '\t' << lane_cycles << '\t' << fitted << '\t'
    << OneLine(message);
  return s.str();
}

ShardOutcome ShardOutcome::Parse(const std::string& text) {
  std::istringstream s(text);
  ShardOutcome o;
  int status = 0;
  s >> o.shard >> status >> o.exit_code >> o.rank >> o.seconds >> o.rows_read >>
      o.rows_kept >> o.rows_rejected >> o.lane_cycles >> o.fitted;
  if (!s || status < 0 || status > 2)
    throw std::logic_error("malformed shard outcome: " + text);
  o.status = static_cast<Status>(status);
  if (s.get() == '\t') std::getline(s, o.message);
  return o;
}

std::vector<ShardOutcome> RunShardsInProcess(const std::vector<int>& order,
                                             const ShardRunner& run,
                                             const ShardObserver& observe) {
  std::vector<ShardOutcome> outcomes;
  for (int shard : order) {
    outcomes.push_back(run(shard));
    if (observe) observe(outcomes.back());
  }
  return outcomes;
}

}  // namespace d2tsc
