"""PPO training, evaluation and replay of supraspinal-drive policies (Stable-Baselines3)."""
