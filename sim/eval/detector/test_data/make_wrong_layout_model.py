#!/usr/bin/env python3
"""Writes wrong_layout.onnx, the test fixture of a model that loads and runs but whose output,
[1, 5, 40, 40], is not the YOLO export layout [1, 4 + classes, N]."""
import pathlib

import torch

model = torch.nn.Conv2d(3, 5, kernel_size=8, stride=8)
torch.onnx.export(model, torch.zeros(1, 3, 320, 320), str(pathlib.Path(__file__).with_name("wrong_layout.onnx")),
                  opset_version=12, input_names=["images"], output_names=["output0"])
