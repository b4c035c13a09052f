"""rsl_rl glue: the double-pass actor as an ``MLPModel`` subclass (rsl-rl-lib 5.x API)."""

from __future__ import annotations

from rsl_rl.models import MLPModel

from saytap_eval.sim.controllers.policy import double_pass


class DoublePassMLPModel(MLPModel):
    """MLPModel whose output mean is the mirror-averaged double pass (paper Sec. 3.2).

    ``obs_opts`` (set by ``ppo.train``) are the actor's observation options; None reads them from the width.
    """

    obs_opts = None

    def forward(self, obs, masks=None, hidden_state=None, stochastic_output: bool = False):
        latent = self.get_latent(obs, masks, hidden_state)
        mean = double_pass(self.mlp, latent, self.obs_opts)
        if self.distribution is not None:
            if stochastic_output:
                self.distribution.update(mean)
                return self.distribution.sample()
            return self.distribution.deterministic_output(mean)
        return mean
