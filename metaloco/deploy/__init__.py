"""Deployment: ONNX export of the actor and the runtime controller (numpy + onnxruntime, no torch)."""
