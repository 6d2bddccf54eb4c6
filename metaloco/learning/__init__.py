"""Learning: policies, rollout storage, recurrent meta-RL PPO, presets and the training runner."""
