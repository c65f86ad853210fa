#include "estimation/io/run_record.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "estimation/io/output_file.h"
#include "estimation/io/test_files.h"
#include "estimation/model/gp_kernels.h"

namespace d2tsc {
namespace {

// A finished run with one input and one output, as a command writes it.
struct FinishedRun {
  std::string dir, input;
  std::vector<std::string> options = {"--seed 1", "--threads 2"};
  FinishedRun() {
    dir = testing::ScratchDir() + "/run";
    std::filesystem::remove_all(dir);
    input = testing::ScratchDir() + "/input.csv";
    std::ofstream(input) << "a,b\n1,2\n";
    RunRecord run("infer", dir, options, {"out.csv", "optional.csv"});
    run.AddInput(input);
    run.AddSummary("fitted", 7);
    OutputFile out(dir + "/out.csv");
    out << "x\n3\n";
    out.Commit();
    run.Finish();
  }
  std::string Check(const std::vector<std::string>& with_options) const {
    RecordedRun recorded;
    return CheckRecordedRun(dir, "infer", with_options, {input}, {"threads"},
                            &recorded);
  }
};

TEST(RunRecordTest, AFinishedRunIsRecognisedWithItsSummary) {
  const FinishedRun r;
  RecordedRun recorded;
  EXPECT_EQ(CheckRecordedRun(r.dir, "infer", {"--seed 1", "--threads 1"},
                             {r.input}, {"threads"}, &recorded),
            "");
  EXPECT_EQ(recorded.summary.at("fitted"), 7.0);
  EXPECT_EQ(recorded.options, r.options);
  // The SIMD path that computed it is recorded, and not compared: another
  // path gives the same bits.
  std::ifstream in(r.dir + "/run.json");
  const std::string json((std::istreambuf_iterator<char>(in)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"simd\": \"" + gp_kernels::ActiveTarget() + "\""),
            std::string::npos)
      << json;
  // Another command's result is not this one's.
  EXPECT_NE(
      CheckRecordedRun(r.dir, "calibrate", r.options, {r.input}, {}, &recorded),
      "");
}

TEST(RunRecordTest, ChangedOptionsInputsOrOutputsAreNotFinished) {
  {
    const FinishedRun r;
    EXPECT_EQ(r.Check({"--seed 2", "--threads 2"}), "its options differ");
  }
  {
    const FinishedRun r;
    std::ofstream(r.input, std::ios::app) << "3,4\n";
    EXPECT_EQ(r.Check(r.options), "input " + r.input + " changed");
  }
  {
    const FinishedRun r;
    std::ofstream(r.dir + "/out.csv", std::ios::app) << "4\n";
    EXPECT_EQ(r.Check(r.options), "output " + r.dir + "/out.csv changed");
  }
  {
    const FinishedRun r;
    std::filesystem::remove(r.dir + "/out.csv");
    EXPECT_EQ(r.Check(r.options), "output " + r.dir + "/out.csv is missing");
  }
  {
    const FinishedRun r;
    std::ofstream(r.dir + "/run.json") << "{\"command\": \"infer\"";
    EXPECT_NE(r.Check(r.options).find("run.json unreadable"),
              std::string::npos);
    std::filesystem::remove(r.dir + "/run.json");
    EXPECT_EQ(r.Check(r.options), "no run.json");
  }
}

}  // namespace
}  // namespace d2tsc

namespace d2tsc {
namespace {

TEST(RunRecordTest, WithoutOptionsDropsByNameNotByPrefix) {
  const std::vector<std::string> options = {"--seed 1", "--threads 2",
                                            "--threads-per-rank 3", "--fd "};
  EXPECT_EQ(
      WithoutOptions(options, ResultNeutralOptions()),
      (std::vector<std::string>{"--seed 1", "--threads-per-rank 3", "--fd "}));
}

}  // namespace
}  // namespace d2tsc
