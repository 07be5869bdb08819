"""gaitstack-tvae: action-pretrained gait skills (trajectory optimisation -> transformer VAE -> latent PPO -> student)."""
