#include "rl/learners/in_sample_step.h"

#include "rl/plan_distribution.h"

namespace d2tsc::rl {

TrainStepLosses InSampleStep(LearnerState& m, const Batch& b,
                             const InSampleRule& rule) {
  torch::Tensor sn = b.s;
  if (rule.noise_sd > 0)
    sn = b.s + torch::clamp(m.Randn(b.s.size(0), m.S) * rule.noise_sd,
                            -rule.noise_clip, rule.noise_clip);
  torch::Tensor q_t;
  {
    torch::NoGradGuard g;
    q_t = torch::min(m.Q(m.q1_target, b.s, b.a), m.Q(m.q2_target, b.s, b.a));
  }
  const torch::Tensor v_loss =
      rule.value_loss(q_t - m.value->forward(sn).squeeze(1));
  LearnerState::Descend(*m.value_opt, v_loss);
  torch::Tensor target, weight;
  {
    torch::NoGradGuard g;
    target = b.r + m.cfg.net.discount * m.value->forward(b.s2).squeeze(1);
    weight = rule.policy_weight(q_t - m.value->forward(b.s).squeeze(1));
  }
  const torch::Tensor q_loss = torch::mse_loss(m.Q(m.q1, sn, b.a), target) +
                               torch::mse_loss(m.Q(m.q2, sn, b.a), target);
  LearnerState::Descend(*m.q_opt, q_loss);
  const torch::Tensor p_loss =
      -(weight * PlanLogProb(m.policy, b.s, b.a, m.cfg.net)).mean();
  LearnerState::Descend(*m.policy_opt, p_loss);
  m.UpdateQTargets();
  return {v_loss.item<double>(), q_loss.item<double>(), p_loss.item<double>()};
}

}  // namespace d2tsc::rl
