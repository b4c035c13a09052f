"""Training: PPO on the batched environment (``ppo``), rsl_rl's model wrappers (``rsl_models``),
warm starts across observation layouts (``warm_start``) and ablation variants (``ablation``);
distillation from the reference MPC (``teacher``, ``labels``, ``distill``) and its PPO fine-tune
(``finetune``).

Rule: imports the sim core and ``sim.controllers``; nothing in sim imports this package except
``sim.benchmark.card`` (a card shows the training configuration).
"""
