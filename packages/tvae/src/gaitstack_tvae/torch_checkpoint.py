"""A torch network and its Adam(W) optimiser as safetensors (no pickle), for the package's own training loops
(``tvae-train``, ``tvae-student``): ``<name>.safetensors`` holds the weights, ``optimiser.safetensors`` the moments
``<param index>.step`` / ``.exp_avg`` / ``.exp_avg_sq``; the param groups are the optimiser's own (rebuilt from the
manifest), so a resumed run takes the same steps."""

from __future__ import annotations

from pathlib import Path

MOMENTS = ("step", "exp_avg", "exp_avg_sq")


def save_torch_checkpoint(folder: Path, name: str, net, optimiser) -> None:
    import torch
    from safetensors.torch import save_file

    folder.mkdir(parents=True, exist_ok=True)
    save_file({k: v.contiguous() for k, v in net.state_dict().items()}, folder / f"{name}.safetensors")
    moments = {
        f"{i}.{k}": torch.as_tensor(s[k]).contiguous()
        for i, s in optimiser.state_dict()["state"].items()
        for k in MOMENTS
    }
    save_file(moments, folder / "optimiser.safetensors")


def load_torch_checkpoint(folder: Path, name: str, net, optimiser) -> None:
    from safetensors.torch import load_file

    net.load_state_dict(load_file(folder / f"{name}.safetensors"))
    moments = load_file(folder / "optimiser.safetensors")
    optimiser.load_state_dict(
        {
            "state": {
                i: {k: moments[f"{i}.{k}"] for k in MOMENTS}
                for i in range(len(list(net.parameters())))
                if f"{i}.exp_avg" in moments
            },
            "param_groups": optimiser.state_dict()["param_groups"],
        }
    )
