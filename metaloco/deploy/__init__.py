"""Deployment: ONNX export, the runtime (state estimator, controller, safety layer, deploy loop; numpy +
onnxruntime, no torch) and a MuJoCo robot behind the runtime's robot interface."""
