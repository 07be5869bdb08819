"""onnxruntime sessions for the package's models (encoder, decoders, policies, the student): CPU, one thread
(small networks run fastest on one, and the machine's other core trains beside them)."""

from __future__ import annotations

from pathlib import Path


def onnx_session(path: Path):
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
