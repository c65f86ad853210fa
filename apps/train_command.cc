// d2tsc train: an offline RL learner on a dataset of d2tsc dataset.
#include <unistd.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/csv_metadata.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "rl/offline_learner.h"

namespace po = boost::program_options;

namespace d2tsc {

int TrainCommand(const std::vector<std::string>& args) {
  OfflineLearnerConfig c;
  std::string algo, action, dataset_dir, out_dir;
  long steps = 0, every = 0, checkpoint_every = 0;
  bool resume = false, no_augment = false;
  po::options_description all(
      "d2tsc train: train an offline RL policy (SQL as in the paper, or the "
      "BC, IQL,\nTD3+BC and CQL baselines) on a d2tsc dataset; the "
      "checkpoint holds the\nnetworks, optimisers, step, generator state and "
      "config.json\n\nusage: d2tsc train --algo sql|iql|td3bc|cql|bc "
      "--dataset DIR --steps N --seed S --out DIR [options]");
  all.add_options()("help,h", "show this help")(
      "algo", po::value(&algo)->default_value("sql"),
      "sql | iql | td3bc | cql | bc")("dataset",
                                      po::value(&dataset_dir)->required(),
                                      "output directory of d2tsc dataset")(
      "steps", po::value(&steps)->required(), "total gradient steps")(
      "seed", po::value(&c.seed)->default_value(1),
      "seed of initialisation, batches and noise")(
      "out", po::value(&out_dir)->required(), "checkpoint directory")(
      "resume", po::bool_switch(&resume),
      "continue the checkpoint in --out up to --steps (same result as one "
      "uninterrupted run)")(
      "train-days", po::value(&c.train_days)->multitoken(),
      "train only on these days of the dataset (default: all)")(
      "log-every", po::value(&every)->default_value(1000),
      "steps between progress lines (losses averaged, steps/s)")(
      "checkpoint-every", po::value(&checkpoint_every)->default_value(10000),
      "steps between checkpoints (and one at the end)")(
      "hidden", po::value(&c.net.hidden)->default_value(256),
      "units per hidden layer")(
      "layers", po::value(&c.net.layers)->default_value(2), "hidden layers")(
      "lr", po::value(&c.net.learning_rate)->default_value(3e-5),
      "Adam learning rate of every network")(
      "batch", po::value(&c.net.batch_size)->default_value(256),
      "transitions per step")("discount", DoubleValue(&c.net.discount, 0.99),
                              "gamma")("reward-offset",
                                       DefaultedValue(&c.net.reward_offset),
                                       "added to the standardised rewards "
                                       "(the paper's N(5, 1))")(
      "alpha", DoubleValue(&c.sql.alpha, 0.01), "SQL regularisation weight")(
      "official-weight", po::bool_switch(&c.sql.official_policy_weight),
      "SQL: weigh the policy by max(Q - V, 0) as the official code, not the "
      "paper's (1 + (Q - V) / 2 alpha)_+")(
      "no-augment", po::bool_switch(&no_augment),
      "SQL: no Gaussian state noise in the V and Q losses (ablation)")(
      "noise", DoubleValue(&c.sql.noise_sd, 0.01),
      "SQL: sd of the state noise (normalised units)")(
      "noise-clip", DoubleValue(&c.sql.noise_clip, 0.025),
      "SQL: clip of the state noise")(
      "expectile", DoubleValue(&c.iql.expectile, 0.7), "IQL: expectile tau")(
      "temperature", DoubleValue(&c.iql.temperature, 3.0),
      "IQL: advantage temperature beta")(
      "td3bc-alpha", DoubleValue(&c.td3bc.alpha, 2.5),
      "TD3+BC: alpha of lambda = alpha / mean |Q|")(
      "cql-penalty", DefaultedValue(&c.cql.penalty),
      "CQL: weight of the conservative penalty")(
      "cql-actions", DefaultedValue(&c.cql.sampled_actions),
      "CQL: penalty actions per state from the policy, and as many uniform "
      "(the cost of a step grows with it; BENCHMARKS.md)")(
      "cql-target-gap", DefaultedValue(&c.cql.target_gap),
      "CQL: > 0 learns the penalty's weight (starting at --cql-penalty) so "
      "that the gap between the sampled plans' log-mean-exp Q and the "
      "data's stays at this (standardised reward units); 0 keeps the weight "
      "fixed")(
      "cql-importance-sampling", DefaultedValue(&c.cql.importance_sampling),
      "CQL: weigh each penalty plan by the inverse of the density it was "
      "drawn from")(
      "cql-uniform-z-box", DefaultedValue(&c.cql.uniform_z_box),
      "CQL: > 0 draws the uniform penalty plans over [-b, b] in each of the "
      "policy's latent coordinates (most near the plan set's corners); 0 "
      "uniform over the plan set")(
      "cql-entropy", DefaultedValue(&c.cql.entropy),
      "CQL: the fixed SAC temperature (standardised reward units)")(
      "cql-policy-warmup", DefaultedValue(&c.cql.policy_warmup),
      "CQL: first gradient steps in which the policy clones the dataset's "
      "plans while the critics learn")(
      "action", po::value(&action)->default_value("median"),
      "the plan the trained policy executes: median (the z-space mean "
      "mapped to a plan), mean (the mean plan) or mode (the most probable "
      "plan); kept in config.json");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "train", all, args, &vm,
          [&] {
            c.algorithm = ParseOfflineAlgorithm(algo);
            c.action = ParsePlanSummary(action);
            if (no_augment) c.sql.noise_sd = 0;
            if (steps < 1) throw OptionError("steps", "must be at least 1");
            if (every < 1) throw OptionError("log-every", "must be at least 1");
            if (checkpoint_every < 1)
              throw OptionError("checkpoint-every", "must be at least 1");
            c.Validate();
          },
          &exit_code))
    return exit_code;
  {
    const OfflineDataset d = ReadOfflineDataset(dataset_dir);
    OfflineLearner learner(d, c);
    if (resume && std::filesystem::exists(out_dir + "/trainer_state.json")) {
      if (OfflineLearnerConfig::FromFile(out_dir + "/config.json").ToJson() !=
          c.ToJson())
        throw InputError(out_dir + "/config.json", 0, "", "",
                         "the checkpoint was trained with other options; "
                         "resume needs the same");
      learner.Load(out_dir);
    }
    std::filesystem::create_directories(out_dir);
    const bool append = learner.step() > 0;
    std::ofstream log = OpenOutputFile(
        out_dir + "/train_log.csv", append ? std::ios::app : std::ios::trunc);
    if (!append) {
      // Appended step by step: the provenance goes to the sidecar now.
      const std::string header =
          "step,value_loss,q_loss,policy_loss,steps_per_s,cql_gap,cql_weight";
      WriteCsvMetadata(
          out_dir + "/train_log.csv",
          ProvenanceHeader("train", EffectiveOptions(vm, {"help"})), header);
      log << header << "\n";
    }
    std::cerr << "d2tsc train: " << OfflineAlgorithmName(c.algorithm) << " on "
              << learner.train_transitions() << " transitions from step "
              << learner.step() << " to " << steps << " (BLAS " << BlasLibrary()
              << ")\n";
    // value, Q and policy losses, CQL's gap and weight: means over the steps
    // since the last line, of the finite ones.
    constexpr int kLogged = 5;
    double sums[kLogged] = {};
    int counts[kLogged] = {};
    auto t0 = std::chrono::steady_clock::now();
    long since = 0;
    const auto start = std::chrono::steady_clock::now();
    const long first = learner.step();
    while (learner.step() < steps) {
      const TrainStepLosses l = learner.Step();
      ++since;
      const double v[kLogged] = {l.value, l.q, l.policy, l.cql_gap,
                                 l.cql_weight};
      for (int k = 0; k < kLogged; ++k)
        if (std::isfinite(v[k])) {
          sums[k] += v[k];
          ++counts[k];
        }
      const long s = learner.step();
      if (s % every == 0 || s == steps) {
        const auto now = std::chrono::steady_clock::now();
        const double rate =
            since / std::chrono::duration<double>(now - t0).count();
        auto mean = [&](int k) {
          return counts[k] ? sums[k] / counts[k] : NAN;
        };
        log << s << ',' << mean(0) << ',' << mean(1) << ',' << mean(2) << ','
            << rate << ',' << mean(3) << ',' << mean(4) << '\n';
        std::cerr << "step " << s << "/" << steps << "  V " << mean(0) << "  Q "
                  << mean(1) << "  pi " << mean(2);
        if (counts[3])
          std::cerr << "  cql gap " << mean(3) << " weight " << mean(4);
        std::cerr << "  " << static_cast<long>(rate) << " steps/s\n";
        for (int k = 0; k < kLogged; ++k) sums[k] = counts[k] = 0;
        since = 0;
        t0 = now;
      }
      if (s % checkpoint_every == 0) {
        CheckOutputStream(log, out_dir + "/train_log.csv");
        learner.Save(out_dir);
      }
    }
    CheckOutputStream(log, out_dir + "/train_log.csv");
    learner.Save(out_dir);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    std::cout << "d2tsc train: " << OfflineAlgorithmName(c.algorithm) << " "
              << learner.step() - first << " steps in " << seconds << " s ("
              << (learner.step() - first) / std::max(seconds, 1e-9)
              << " steps/s); checkpoint " << out_dir << "\n";
  }
  return 0;
}

}  // namespace d2tsc
