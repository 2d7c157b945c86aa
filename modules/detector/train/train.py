#!/usr/bin/env python3
"""Trains the detector's small drone model on mpcde-detector-dataset output and exports it to ONNX
(retrain.sh runs the whole recipe).

The exported graph has one input, images [1, 3, S, S] (RGB, 0..1, letterboxed), and one output,
output0 [1, 5, N]: centre-x, centre-y, width, height in input pixels and the drone score, the
layout of a one-class YOLOv8 / YOLO11 export. Three grid heads (strides 8, 16 and 32) are decoded
into it inside the graph, so the C++ side reads this model and a user's YOLO export the same way.
"""
import argparse
import math
import pathlib
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

STRIDES = (8, 16, 32)
GRID = STRIDES[-1]  # training crops start on the coarsest grid, where every head sees the same cells
# The longest sides (pixels) each head learns; neighbouring heads share a range.
LEVEL_SIDES = {8: (0, 48), 16: (24, 128), 32: (64, 1e9)}
LETTERBOX_GREY = 114  # the pad value of YOLO's letterbox
CENTRED_CROPS = 0.8  # the share of training crops placed around a drone, the rest anywhere


def conv(cin, cout, stride=1, kernel=3):
    return nn.Sequential(nn.Conv2d(cin, cout, kernel, stride, kernel // 2, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class DroneNet(nn.Module):
    """Plain conv backbone to stride 32, a top-down link from stride 16 to 8, and a 5-channel head
    per level: (x, y, w, h, score) logits per grid cell."""

    def __init__(self):
        super().__init__()
        self.stride4 = nn.Sequential(conv(3, 16, 2), conv(16, 32, 2))
        self.stride8 = nn.Sequential(conv(32, 48, 2), conv(48, 48))
        self.stride16 = nn.Sequential(conv(48, 64, 2), conv(64, 64), conv(64, 64))
        self.stride32 = nn.Sequential(conv(64, 96, 2), conv(96, 96))
        self.lateral = conv(64, 48, kernel=1)
        self.fuse8 = conv(48, 48)
        self.heads = nn.ModuleDict({"8": nn.Conv2d(48, 5, 1), "16": nn.Conv2d(64, 5, 1), "32": nn.Conv2d(96, 5, 1)})
        for head in self.heads.values():
            nn.init.constant_(head.bias[4], -math.log(99.0))  # start at a score of 0.01

    def forward(self, x):
        c8 = self.stride8(self.stride4(x))
        c16 = self.stride16(c8)
        c32 = self.stride32(c16)
        p8 = self.fuse8(c8 + F.interpolate(self.lateral(c16), scale_factor=2.0, mode="nearest"))
        return {8: self.heads["8"](p8), 16: self.heads["16"](c16), 32: self.heads["32"](c32)}


def decode_constants(stride, rows, cols):
    """box = sigmoid * A + sigmoid^2 * B + C, channel-wise: centre (2s - 0.5 + cell) * stride,
    size (4s)^2 * stride, score s. Elementwise only, so that any ONNX runtime reads it."""
    gy, gx = torch.meshgrid(torch.arange(rows, dtype=torch.float32),
                            torch.arange(cols, dtype=torch.float32), indexing="ij")
    a = torch.zeros(1, 5, rows, cols)
    b = torch.zeros(1, 5, rows, cols)
    c = torch.zeros(1, 5, rows, cols)
    a[0, 0:2] = 2 * stride
    a[0, 4] = 1
    b[0, 2:4] = 16 * stride
    c[0, 0] = (gx - 0.5) * stride
    c[0, 1] = (gy - 0.5) * stride
    return a, b, c


def decode(logits, constants):
    """Head logits [B, 5, H, W] -> centre-x, centre-y, width, height (input pixels) and score."""
    a, b, c = constants
    s = torch.sigmoid(logits)
    return s * a + s * s * b + c


class Exported(nn.Module):
    """The network with its heads decoded and flattened into [1, 5, N]."""

    def __init__(self, net, size):
        super().__init__()
        self.net = net
        for stride in STRIDES:
            for name, t in zip("abc", decode_constants(stride, size // stride, size // stride)):
                self.register_buffer(f"{name}{stride}", t)

    def forward(self, x):
        boxes = [decode(logits, [getattr(self, f"{name}{stride}") for name in "abc"]).reshape(1, 5, -1)
                 for stride, logits in self.net(x).items()]
        return torch.cat(boxes, dim=2)


# ------------------------------------------------------------------------------------------------
# Data


def read_ppm(path):
    data = path.read_bytes()
    magic, size, maxval, pixels = data.split(b"\n", 3)
    width, height = map(int, size.split())
    if magic != b"P6" or maxval != b"255":
        raise ValueError(f"{path}: not a binary 8-bit PPM")
    return np.frombuffer(pixels, np.uint8, width * height * 3).reshape(height, width, 3)


def read_boxes(path, width, height):
    """YOLO label lines -> [k, 4] pixel corners (u_min, v_min, u_max, v_max)."""
    rows = [list(map(float, line.split()[1:5])) for line in path.read_text().splitlines() if line.strip()]
    b = np.array(rows, np.float32).reshape(-1, 4)
    return np.stack([(b[:, 0] - b[:, 2] / 2) * width, (b[:, 1] - b[:, 3] / 2) * height,
                     (b[:, 0] + b[:, 2] / 2) * width, (b[:, 1] + b[:, 3] / 2) * height], axis=1)


def letterbox_geometry(width, height, size):
    scale = min(size / width, size / height)
    new_w, new_h = round(width * scale), round(height * scale)
    # Ultralytics' rounding: the odd pixel goes to the bottom and right.
    left, top = round((size - new_w) / 2 - 0.1), round((size - new_h) / 2 - 0.1)
    return scale, new_w, new_h, left, top


def load_dataset(root, size):
    """All images letterboxed to size x size (uint8 [N, 3, S, S]) with their boxes moved along."""
    paths = sorted((root / "images").glob("*.ppm"))
    if not paths:
        raise SystemExit(f"no images in {root / 'images'}")
    images = np.full((len(paths), 3, size, size), LETTERBOX_GREY, np.uint8)
    labels, ignores = [], []
    for i, path in enumerate(paths):
        rgb = read_ppm(path)
        height, width, _ = rgb.shape
        scale, new_w, new_h, left, top = letterbox_geometry(width, height, size)
        chw = rgb.transpose(2, 0, 1)
        if (new_w, new_h) != (width, height):
            chw = F.interpolate(torch.from_numpy(chw.copy())[None].float(), size=(new_h, new_w), mode="bilinear",
                                align_corners=False)[0].round().clamp(0, 255).to(torch.uint8).numpy()
        images[i, :, top:top + new_h, left:left + new_w] = chw
        shift = np.array([left, top, left, top], np.float32)
        for sub, out in (("labels", labels), ("ignore", ignores)):
            out.append(read_boxes(root / sub / (path.stem + ".txt"), width, height) * scale + shift)
    return images, labels, ignores


def crop_batch(images, labels, ignores, indices, crop, rng):
    """Crops (see crop_origin), random horizontal flips and light colour jitter. Boxes the crop
    cuts to under half their area become ignored."""
    crops = np.empty((len(indices), 3, crop, crop), np.uint8)
    flips = rng.random(len(indices)) < 0.5
    batch_labels, batch_ignores = [], []
    for k, (i, flip) in enumerate(zip(indices, flips)):
        x0, y0 = crop_origin(labels[i], images.shape[-1], crop, rng)
        crops[k] = images[i, :, y0:y0 + crop, x0:x0 + crop]
        keep, cut = clip_boxes(labels[i], x0, y0, crop)
        _, ignored = clip_boxes(ignores[i], x0, y0, crop)
        ignored = np.concatenate([ignored, cut])
        if flip:
            crops[k] = crops[k, :, :, ::-1]
            keep, ignored = flip_boxes(keep, crop), flip_boxes(ignored, crop)
        batch_labels.append(keep)
        batch_ignores.append(ignored)
    gain = rng.uniform(0.9, 1.1, (len(indices), 3)) * rng.uniform(0.75, 1.25, (len(indices), 1))
    batch = torch.from_numpy(crops).float() * torch.from_numpy(gain.astype(np.float32) / 255)[:, :, None, None]
    return batch.clamp_(0, 1), batch_labels, batch_ignores


def crop_origin(boxes, size, crop, rng):
    """Top-left corner of a crop, on the coarsest grid: mostly around a random drone, holding all of
    it when it fits (so that near drones are learnt whole), otherwise anywhere."""
    last = (size - crop) // GRID
    if len(boxes) == 0 or rng.random() >= CENTRED_CROPS:
        return rng.integers(0, last + 1, 2) * GRID
    box = boxes[rng.integers(len(boxes))]
    lo = np.clip(np.ceil((box[2:] - crop) / GRID), 0, last)  # crops from lo to hi hold the box
    hi = np.clip(np.floor(box[:2] / GRID), 0, last)
    centred = np.clip(np.round(((box[:2] + box[2:]) / 2 - crop / 2) / GRID), 0, last)
    cell = np.where(lo <= hi, lo + np.floor(rng.random(2) * (hi - lo + 1)), centred)
    return cell.astype(int) * GRID


def clip_boxes(boxes, x0, y0, crop):
    """Boxes in crop coordinates: (kept, cut to under half their area or to a sliver)."""
    shifted = boxes - np.array([x0, y0, x0, y0], np.float32)
    clipped = shifted.clip(0, crop)
    area = lambda b: (b[:, 2] - b[:, 0]).clip(0) * (b[:, 3] - b[:, 1]).clip(0)
    whole = area(shifted)
    visible = area(clipped)
    kept = (visible >= 0.5 * whole) & (clipped[:, 2] - clipped[:, 0] >= 2) & (clipped[:, 3] - clipped[:, 1] >= 1)
    return clipped[kept], clipped[~kept & (visible > 0)]


def flip_boxes(boxes, width):
    return np.stack([width - boxes[:, 2], boxes[:, 1], width - boxes[:, 0], boxes[:, 3]], axis=1)


# ------------------------------------------------------------------------------------------------
# Assignment and loss


def assign(boxes_per_image, ignores_per_image, stride, rows, cols):
    """Per level: the cell holding each box centre and its two nearest neighbours (YOLOv5's
    rule, which the decoded centre range of -0.5..1.5 cells covers) are positives; the cells an
    ignored box would take are left out of the score loss."""
    n = len(boxes_per_image)
    target = np.zeros((n, rows, cols, 4), np.float32)
    positive = np.zeros((n, rows, cols), bool)
    counted = np.ones((n, rows, cols), bool)
    lo, hi = LEVEL_SIDES[stride]
    for i, (boxes, ignores) in enumerate(zip(boxes_per_image, ignores_per_image)):
        for box in ignores:
            for cell in cells_of(box, stride, rows, cols):
                counted[(i,) + cell] = False
        # Larger boxes first, so that a small box sharing a cell keeps it.
        for box in sorted(boxes, key=lambda b: -(b[2] - b[0]) * (b[3] - b[1])):
            if not lo <= max(box[2] - box[0], box[3] - box[1]) <= hi:
                continue
            for cell in cells_of(box, stride, rows, cols):
                positive[(i,) + cell] = True
                counted[(i,) + cell] = True
                target[(i,) + cell] = box
    return torch.from_numpy(target), torch.from_numpy(positive), torch.from_numpy(counted)


def cells_of(box, stride, rows, cols):
    cx, cy = (box[0] + box[2]) / 2 / stride, (box[1] + box[3]) / 2 / stride
    gx, gy = min(int(cx), cols - 1), min(int(cy), rows - 1)
    cells = [(gy, gx), (gy, gx + (1 if cx - gx >= 0.5 else -1)), (gy + (1 if cy - gy >= 0.5 else -1), gx)]
    return [(y, x) for y, x in cells if 0 <= y < rows and 0 <= x < cols]


def giou(pred, target):
    """Generalised IoU of corner boxes [..., 4]."""
    lt = torch.max(pred[..., :2], target[..., :2])
    rb = torch.min(pred[..., 2:], target[..., 2:])
    inter = (rb - lt).clamp(min=0).prod(-1)
    area = lambda b: (b[..., 2:] - b[..., :2]).clamp(min=0).prod(-1)
    union = area(pred) + area(target) - inter
    enclose = (torch.max(pred[..., 2:], target[..., 2:]) - torch.min(pred[..., :2], target[..., :2])).prod(-1)
    iou = inter / union.clamp(min=1e-6)
    return iou - (enclose - union) / enclose.clamp(min=1e-6)


def focal_loss(logits, positive, gamma=2.0, alpha=0.25):
    p = torch.sigmoid(logits)
    ce = F.binary_cross_entropy_with_logits(logits, positive.float(), reduction="none")
    p_true = torch.where(positive, p, 1 - p)
    weight = torch.where(positive, torch.full_like(p, alpha), torch.full_like(p, 1 - alpha))
    return weight * (1 - p_true) ** gamma * ce


def detection_loss(outputs, labels, ignores):
    score_loss, box_loss, positives = 0.0, 0.0, 0
    for stride, logits in outputs.items():
        _, _, rows, cols = logits.shape
        target, positive, counted = assign(labels, ignores, stride, rows, cols)
        score_loss = score_loss + focal_loss(logits[:, 4], positive)[counted].sum()
        if positive.any():
            box = decode(logits, decode_constants(stride, rows, cols)).permute(0, 2, 3, 1)[positive]
            corners = torch.cat([box[:, :2] - box[:, 2:4] / 2, box[:, :2] + box[:, 2:4] / 2], dim=1)
            box_loss = box_loss + (1 - giou(corners, target[positive])).sum()
            positives += int(positive.sum())
    positives = max(positives, 1)
    return score_loss / positives, box_loss / positives


# ------------------------------------------------------------------------------------------------


def train(args):
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    torch.set_num_threads(args.threads)
    started = time.time()
    images, labels, ignores = load_dataset(args.data, args.input_size)
    print(f"train: {len(images)} images, {sum(len(b) for b in labels)} drones "
          f"({time.time() - started:.0f} s to load)", flush=True)

    net = DroneNet().to(memory_format=torch.channels_last)
    optimiser = torch.optim.AdamW(net.parameters(), lr=args.lr, weight_decay=5e-4)
    steps_per_epoch = len(images) // args.batch
    total_steps = args.epochs * steps_per_epoch
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=args.lr, total_steps=total_steps,
                                                   pct_start=0.1)
    net.train()
    for epoch in range(args.epochs):
        order = rng.permutation(len(images))
        totals = np.zeros(2)
        for step in range(steps_per_epoch):
            indices = order[step * args.batch:(step + 1) * args.batch]
            batch, batch_labels, batch_ignores = crop_batch(images, labels, ignores, indices, args.crop, rng)
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=args.precision == "bf16"):
                outputs = net(batch.to(memory_format=torch.channels_last))
            outputs = {stride: logits.float() for stride, logits in outputs.items()}
            score_loss, box_loss = detection_loss(outputs, batch_labels, batch_ignores)
            loss = score_loss + args.box_weight * box_loss
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            totals += [float(score_loss), float(box_loss)]
        totals /= steps_per_epoch
        print(f"epoch {epoch + 1}/{args.epochs}: score loss {totals[0]:.4f}, box loss {totals[1]:.4f} "
              f"({time.time() - started:.0f} s)", flush=True)
    return net


def export(net, size, path):
    net.eval()
    model = Exported(net.to(memory_format=torch.contiguous_format), size).eval()
    dummy = torch.zeros(1, 3, size, size)
    with torch.no_grad():
        torch.onnx.export(model, dummy, str(path), opset_version=12, input_names=["images"],
                          output_names=["output0"], do_constant_folding=True)
    print(f"export: {path} ({path.stat().st_size / 1024:.0f} KiB), output {tuple(model(dummy).shape)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--data", type=pathlib.Path, required=True, help="mpcde-detector-dataset output")
    parser.add_argument("--out", type=pathlib.Path, required=True, help="ONNX file to write")
    parser.add_argument("--input-size", type=int, default=320, help="square network input (pixels)")
    parser.add_argument("--crop", type=int, default=224, help="training crop side (pixels)")
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--box-weight", type=float, default=5.0, help="GIoU loss weight")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--precision", choices=("bf16", "fp32"), default="bf16",
                        help="of the network during training (bf16: about twice as fast on CPUs with "
                             "AVX512-BF16, still correct elsewhere); the export is fp32")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if args.input_size % GRID or args.crop % GRID or args.crop > args.input_size:
        parser.error(f"--input-size and --crop must be multiples of {GRID}, crop <= input size")
    export(train(args), args.input_size, args.out)


if __name__ == "__main__":
    main()
