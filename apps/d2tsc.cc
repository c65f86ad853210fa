// d2tsc: the toolkit's command line, with git-style subcommands. Built
// twice: d2tsc, without LibTorch, which hands the commands that need it
// (train, simulate --policy) to d2tsc-torch beside it, and d2tsc-torch,
// with every command (D2TSC_WITH_TORCH).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/exit_codes.h"
#include "estimation/inference/process_memory.h"
#include "estimation/model/gp_kernels.h"

namespace {

const char kUsage[] =
    "usage: d2tsc <command> [options]\n"
    "\n"
    "Queue, delay and reward inference at signalized intersections from "
    "coarse\n"
    "detector data (D2TSC, AAAI 2024).\n"
    "\n"
    "commands:\n"
    "  infer      fit the shockwave queuing model to every lane-cycle "
    "(parallel MH\n"
    "             chains under a GP likelihood, or the Ceres smoothed fit); "
    "write\n"
    "             max queue and delay with credible intervals per lane-cycle "
    "and\n"
    "             the reward per 5-min interval\n"
    "  label      infer over a manifest of many intersection-days, "
    "resumably; across\n"
    "             machines with mpirun\n"
    "  split      cut a long field export into day shards and a manifest for "
    "label\n"
    "  calibrate  calibrate each lane's fundamental diagram (jam spacing, "
    "t^S,\n"
    "             free speed) with NLopt; write fd_lanes.json for infer --fd\n"
    "  synth      write a model-generated intersection day (data and model "
    "truth)\n"
    "  scenario   build the SUMO network of the 17-lane test intersection, "
    "or\n"
    "             describe a traffic light of your own net as "
    "intersection.json\n"
    "  record     record one junction of your own SUMO scenario as infer and\n"
    "             validate read it\n"
    "  simulate   run a SUMO day in closed loop under a controller; write the "
    "coarse\n"
    "             detector data and the ground truth\n"
    "  validate   estimates against SUMO ground truth (MAE, MAPE, R^2, "
    "coverage)\n"
    "  report     the self-contained HTML audit report\n"
    "  dataset    offline RL transitions from coarse data and inferred "
    "rewards\n"
    "  train      train SQL (the paper's learner) or a baseline (BC, IQL, "
    "TD3+BC,\n"
    "             CQL) on a dataset; resumable checkpoints\n"
    "  evaluate   learned policies next to fixed and conventional "
    "controllers in\n"
    "             the SUMO closed loop, total delay and queue per day\n"
    "\n"
    "Run 'd2tsc <command> --help' for the options of a command.\n"
    "\n"
    "exit codes: 0 done; 64 bad usage; 65 bad input data; 66 input cannot be\n"
    "opened; 70 internal error; 71 system failure; 73 output cannot be\n"
    "created; 74 output write failed; 1 some work failed (evaluate, label)\n";

#ifndef D2TSC_WITH_TORCH
// The commands that run a LibTorch network: train, and simulate with a
// learned policy.
bool NeedsTorch(const std::string& cmd, const std::vector<std::string>& args) {
  if (cmd == "train") return true;
  if (cmd != "simulate") return false;
  for (const std::string& a : args)
    if (a == "--policy" || a.rfind("--policy=", 0) == 0) return true;
  return false;
}

// Replaces this process with d2tsc-torch, from the directory of this
// executable, with the same arguments; returns only on failure.
int RunTorchBinary(char** argv) {
  std::error_code ec;
  const std::filesystem::path self =
      std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string torch =
      (ec ? std::filesystem::path(argv[0]) : self).parent_path() /
      "d2tsc-torch";
  argv[0] = const_cast<char*>(torch.c_str());
  execv(torch.c_str(), argv);
  std::fprintf(stderr,
               "d2tsc: %s needs LibTorch, which d2tsc-torch holds; cannot run "
               "%s: %s\n",
               argv[1], torch.c_str(), std::strerror(errno));
  return d2tsc::kExitOsError;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return d2tsc::kExitUsage;
  }
  // Every command frees and reallocates per-item buffers in its loops.
  d2tsc::ConfigureProcessMemory();
  const std::string cmd = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  auto Guarded = [&](int (*command)(const std::vector<std::string>&)) {
    return d2tsc::RunCommandGuarded(cmd, [&] { return command(args); });
  };
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  try {
    d2tsc::gp_kernels::LimitToTargetFromEnvironment();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "d2tsc: %s\n", e.what());
    return d2tsc::kExitUsage;
  }
  if (cmd == "--version") {
    // The SIMD path the sampler's kernels dispatch to on this machine.
    std::printf("d2tsc %s\nSIMD: %s (runnable here: %s)\n", D2TSC_VERSION,
                d2tsc::gp_kernels::ActiveTarget().c_str(),
                d2tsc::gp_kernels::RunnableTargetNames().c_str());
    return 0;
  }
  if (cmd == "infer") return Guarded(d2tsc::InferCommand);
  if (cmd == "label") return Guarded(d2tsc::LabelCommand);
  if (cmd == "split") return Guarded(d2tsc::SplitCommand);
  if (cmd == "calibrate") return Guarded(d2tsc::CalibrateCommand);
  if (cmd == "dataset") return Guarded(d2tsc::DatasetCommand);
#ifdef D2TSC_WITH_TORCH
  if (cmd == "train") return Guarded(d2tsc::TrainCommand);
#else
  if (NeedsTorch(cmd, args)) return RunTorchBinary(argv);
#endif
  if (cmd == "evaluate") return Guarded(d2tsc::EvaluateCommand);
  if (cmd == "synth") return Guarded(d2tsc::SynthCommand);
  if (cmd == "scenario") return Guarded(d2tsc::ScenarioCommand);
  if (cmd == "record") return Guarded(d2tsc::RecordCommand);
  if (cmd == "simulate") return Guarded(d2tsc::SimulateCommand);
  if (cmd == "validate") return Guarded(d2tsc::ValidateCommand);
  if (cmd == "report") return Guarded(d2tsc::ReportCommand);
  std::fprintf(stderr, "d2tsc: unknown command '%s'\n\n%s", cmd.c_str(),
               kUsage);
  return d2tsc::kExitUsage;
}
