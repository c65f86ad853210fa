// Conservative Q-Learning, CQL(H) (Kumar et al. 2020) on a SAC learner with
// a fixed temperature: the critics' Bellman loss plus a penalty pushing Q
// down on actions sampled from the policy and uniformly over the plan set,
// and up on the dataset's.
#include "rl/learners/learners.h"
#include "rl/losses.h"
#include "rl/plan_distribution.h"

namespace d2tsc::rl {

namespace {

// A reparameterised draw from the policy at states st, with its log-density.
torch::Tensor SamplePolicy(LearnerState& m, const torch::Tensor& st,
                           torch::Tensor* logp) {
  auto [mu, log_std] = PolicyHead(m.policy, st, m.cfg.net);
  const torch::Tensor z = mu + log_std.exp() * m.Randn(st.size(0), m.Z);
  const torch::Tensor act = ZToAction(z);
  *logp = GaussianLogPdf(z, mu, log_std) - LogDetJacobian(act);
  return act;
}

}  // namespace

TrainStepLosses CqlStep(LearnerState& m, const Batch& b) {
  const CqlConfig& c = m.cfg.cql;
  const double ent = c.entropy;
  const int n = c.sampled_actions;
  const int64_t B = b.s.size(0);
  torch::Tensor target;
  {
    torch::NoGradGuard g;
    torch::Tensor logp2;
    const torch::Tensor a2 = SamplePolicy(m, b.s2, &logp2);
    target =
        b.r + m.cfg.net.discount * (torch::min(m.Q(m.q1_target, b.s2, a2),
                                               m.Q(m.q2_target, b.s2, a2)) -
                                    ent * logp2);
  }
  // Penalty actions: n from the policy, n uniform over the plan set.
  torch::Tensor s_rep = b.s.repeat_interleave(n, 0), a_pi, a_uni;
  {
    torch::NoGradGuard g;
    torch::Tensor unused;
    a_pi = SamplePolicy(m, s_rep, &unused);
    const torch::Tensor cyc = m.Uniform(B * n, 1, 1e-3f, 1 - 1e-3f);
    const torch::Tensor e = -torch::log(m.Uniform(B * n, m.A - 1, 1e-6f, 1));
    a_uni = torch::cat({cyc, e / e.sum(1, true)}, 1);
  }
  torch::Tensor q_loss = torch::zeros({});
  for (torch::nn::Sequential* q : {&m.q1, &m.q2}) {
    const torch::Tensor qd = m.Q(*q, b.s, b.a);
    const torch::Tensor qs = torch::cat(
        {m.Q(*q, s_rep, a_pi).view({B, n}), m.Q(*q, s_rep, a_uni).view({B, n})},
        1);
    q_loss =
        q_loss + torch::mse_loss(qd, target) + c.penalty * CqlPenalty(qs, qd);
  }
  LearnerState::Descend(*m.q_opt, q_loss);
  torch::Tensor logp;
  const torch::Tensor ap = SamplePolicy(m, b.s, &logp);
  const torch::Tensor p_loss =
      (ent * logp - torch::min(m.Q(m.q1, b.s, ap), m.Q(m.q2, b.s, ap))).mean();
  LearnerState::Descend(*m.policy_opt, p_loss);
  m.UpdateQTargets();
  return {NAN, q_loss.item<double>(), p_loss.item<double>()};
}

}  // namespace d2tsc::rl
