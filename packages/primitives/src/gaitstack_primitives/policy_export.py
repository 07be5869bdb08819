"""ONNX export of a trained SB3 PPO policy, with the observation normaliser inside the graph.

    a = clip(mu(clip((o - mean) / sqrt(var + eps), -c, c)), -1, 1)

mu is the Gaussian policy's mean (the deterministic action SB3's ``predict(deterministic=True)``
returns before its own clipping to the action bounds). Input ``obs`` (B, D) float32, output
``action`` (B, n) float32. :class:`OnnxPolicy` runs it with onnxruntime, with no torch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def export_onnx(model, obs_mean: np.ndarray, obs_var: np.ndarray, clip_obs: float, epsilon: float, path: Path) -> None:
    from gaitstack_primitives.torch_setup import import_torch

    torch = import_torch()

    class Deterministic(torch.nn.Module):
        def __init__(self, policy) -> None:
            super().__init__()
            self.policy = policy
            self.register_buffer("mean", torch.as_tensor(obs_mean, dtype=torch.float32))
            self.register_buffer("std", torch.sqrt(torch.as_tensor(obs_var, dtype=torch.float32) + epsilon))
            self.clip_obs = float(clip_obs)

        def forward(self, obs):
            x = torch.clamp((obs - self.mean) / self.std, -self.clip_obs, self.clip_obs)
            features = self.policy.extract_features(x, self.policy.pi_features_extractor)
            latent = self.policy.mlp_extractor.forward_actor(features)
            return torch.clamp(self.policy.action_net(latent), -1.0, 1.0)

    module = Deterministic(model.policy).eval()
    dummy = torch.zeros((1, len(obs_mean)), dtype=torch.float32)
    path.parent.mkdir(parents=True, exist_ok=True)
    with torch.no_grad():
        torch.onnx.export(
            module,
            (dummy,),
            str(path),
            input_names=["obs"],
            output_names=["action"],
            dynamic_shapes=({0: torch.export.Dim("batch")},),
            opset_version=18,
            dynamo=True,
            external_data=False,
            verbose=False,
        )


class OnnxPolicy:
    """The exported policy under onnxruntime (one intra-op thread)."""

    def __init__(self, path: Path) -> None:
        import onnxruntime as ort
        from gaitstack import GaitstackError

        options = ort.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        path = Path(path)
        fix = "Export the primitive again with `gaitstack train` / `gaitstack primitives add`"
        if not path.is_file():
            raise GaitstackError(f"'{path}' does not exist", where=str(path.parent), fix=fix)
        try:
            self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
            inputs, outputs = self.session.get_inputs(), self.session.get_outputs()
            self.obs_size = int(inputs[0].shape[1])
        except Exception as exc:  # onnxruntime raises its own exception types for every broken file
            raise GaitstackError(
                f"'{path}' is not a loadable ONNX policy: {str(exc).strip().splitlines()[0][:200]}",
                where=str(path.parent),
                fix=fix,
            ) from None
        if len(inputs) != 1 or inputs[0].name != "obs" or not outputs or outputs[0].name != "action":
            raise GaitstackError(
                f"'{path}' is an ONNX graph but not a gaitstack policy (inputs "
                f"{[i.name for i in inputs]}, outputs {[o.name for o in outputs]}; expected obs -> action)",
                where=str(path.parent),
                fix=fix,
            )

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32).reshape(-1, self.obs_size)
        return self.session.run(["action"], {"obs": obs})[0]
