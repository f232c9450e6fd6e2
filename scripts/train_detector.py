#!/usr/bin/env python3
"""Train swarmsight's small learned drone detector on rendered frames and
export it as ONNX with exactly the output layout of an Ultralytics YOLOv8
detection export, so the production backend (YoloOnnxBoxDetector, cv::dnn)
runs it as it would run a real YOLOv8 model.

Data: the output of `swarmsight perception dataset` (gray PNG, 16-bit depth
PNG in mm, YOLO labels). Not part of the test suite; needs Debian's
python3-torch (CPU) and python3-pil (pulled in by python3-matplotlib).

Input (as the backend builds it, yolo_onnx_box_detector.cpp): one NCHW float
blob [1, 2, H, W]; channel 0 = depth / 5 m clipped to [0, 1] (0 = invalid),
channel 1 = gray / 255. The network input is 320x256 (a multiple of the
largest stride, 32, as Ultralytics requires of imgsz): the 640x480 frame is
halved to 320x240 exactly as cv::resize does it at scale 0.5 (INTER_NEAREST
for depth takes pixel (2i, 2j), INTER_LINEAR for gray averages the 2x2 block)
and letterboxed with 8 rows above and below (depth 0, gray 114 / 255).

Output: "output0" [1, 4 + nc, anchors] (nc = 1), rows cx, cy, w, h in input
pixels and the class score after a sigmoid, no objectness; anchors are the
cells of the stride 8, 16, 32 grids, row-major, level after level, at cell
centres (offset 0.5); boxes come from DFL distances (reg_max 16) to the anchor
point times the stride. This follows Ultralytics' Detect head
(ultralytics/nn/modules/head.py: Detect._inference, _get_decode_boxes,
decode_bboxes; ultralytics/utils/tal.py: make_anchors, dist2bbox;
ultralytics/nn/modules/block.py: DFL) and its ONNX export
(ultralytics/engine/exporter.py export_onnx: input "images", output "output0",
shape (1, 84, 8400) for 80 classes at 640x640); see docs/perception.md.

Usage:
  nice -n 10 /usr/bin/python3 scripts/train_detector.py --data DIR --out models/drone_yolo.onnx \
      [--epochs 7] [--seed 1] [--threads 2]   (the shipped model: exactly these)
"""
import argparse
import json
import math
import os
import random
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

IN_W, IN_H = 320, 256  # a multiple of the largest stride (32), as Ultralytics requires of imgsz
IMG_H = 240  # 480 / 2: the letterboxed frame, PAD_Y rows of padding above and below
PAD_Y = (IN_H - IMG_H) // 2
STRIDES = (8, 16, 32)
REG_MAX = 16
NC = 1
DEPTH_NORM_M = 5.0


# --------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------
def load_split(root, split, limit=0):
    """Returns (x uint8/float16 arrays, list of label arrays [n, 4] xyxy in input pixels)."""
    img_dir = os.path.join(root, "images", split)
    stems = sorted(f[:-4] for f in os.listdir(img_dir) if f.endswith(".png"))
    if limit:
        stems = stems[:limit]
    # Letterbox padding as the backend's: depth 0 (invalid), gray 114.
    depth = np.zeros((len(stems), IN_H, IN_W), np.float16)
    gray = np.full((len(stems), IN_H, IN_W), 114 / 255.0, np.float16)
    labels = []
    for k, s in enumerate(stems):
        g = np.asarray(Image.open(os.path.join(img_dir, s + ".png")), dtype=np.float32)
        d = np.asarray(Image.open(os.path.join(root, "depth", split, s + ".png")), dtype=np.float32)
        if g.shape != (2 * IMG_H, 2 * IN_W) or d.shape != g.shape:
            sys.exit(f"{s}: expected 640x480 frames, got {g.shape} / {d.shape}")
        gray[k, PAD_Y:PAD_Y + IMG_H] = 0.25 / 255.0 * (g[0::2, 0::2] + g[1::2, 0::2] + g[0::2, 1::2] + g[1::2, 1::2])
        depth[k, PAD_Y:PAD_Y + IMG_H] = np.clip(d[0::2, 0::2] * 1e-3 / DEPTH_NORM_M, 0.0, 1.0)
        boxes = []
        with open(os.path.join(root, "labels", split, s + ".txt")) as f:
            for line in f:
                c, cx, cy, w, h = line.split()
                cx, cy, w, h = float(cx) * IN_W, float(cy) * IMG_H + PAD_Y, float(w) * IN_W, float(h) * IMG_H
                boxes.append([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])
        labels.append(np.array(boxes, np.float32).reshape(-1, 4))
    return depth, gray, labels, stems


def make_batch(depth, gray, labels, idx, flip):
    x = np.empty((len(idx), 2, IN_H, IN_W), np.float32)
    tgts = []
    for b, (i, fl) in enumerate(zip(idx, flip)):
        d = depth[i].astype(np.float32)
        g = gray[i].astype(np.float32)
        t = labels[i].copy()
        if fl:  # horizontal flip: the scene statistics are left-right symmetric
            d, g = d[:, ::-1], g[:, ::-1]
            t[:, [0, 2]] = IN_W - t[:, [2, 0]]
        x[b, 0], x[b, 1] = d, g
        tgts.append(torch.from_numpy(t))
    return torch.from_numpy(x), tgts


# --------------------------------------------------------------------------
# Model
# --------------------------------------------------------------------------
class Conv(nn.Sequential):
    def __init__(self, c1, c2, k=3, s=1):
        super().__init__(nn.Conv2d(c1, c2, k, s, k // 2, bias=False), nn.BatchNorm2d(c2), nn.SiLU())


class DFL(nn.Module):
    """Expected value of the softmax over reg_max bins, as Ultralytics' DFL."""

    def __init__(self, c1=REG_MAX):
        super().__init__()
        self.conv = nn.Conv2d(c1, 1, 1, bias=False).requires_grad_(False)
        self.conv.weight.data[:] = torch.arange(c1, dtype=torch.float).view(1, c1, 1, 1)
        self.c1 = c1

    def forward(self, x):
        # Fixed shapes (batch 1 in the export, no Shape ops in the graph): OpenCV
        # 4.6's ONNX importer cannot evaluate shape arithmetic.
        b, a = int(x.shape[0]), int(x.shape[2])
        return self.conv(x.view(b, 4, self.c1, a).transpose(2, 1).softmax(1)).view(b, 4, a)


class TinyYolo(nn.Module):
    def __init__(self, widths=(16, 24, 40, 56)):
        super().__init__()
        w = widths
        # A 4x4 stride-4 patch convolution as the stem: the CPU budget (2 shared
        # cores, 30 minutes) does not pay for full-resolution 3x3 layers.
        self.stem = nn.Sequential(nn.Conv2d(2, w[0], 4, 4), nn.BatchNorm2d(w[0]), nn.SiLU())  # stride 4
        self.p3 = nn.Sequential(Conv(w[0], w[1], 3, 2), Conv(w[1], w[1]))  # stride 8
        self.p4 = nn.Sequential(Conv(w[1], w[2], 3, 2), Conv(w[2], w[2]))  # stride 16
        self.p5 = nn.Sequential(Conv(w[2], w[3], 3, 2), Conv(w[3], w[3]))  # stride 32
        chans = (w[1], w[2], w[3])
        # One shared 3x3 conv per level, then 1x1 box (4 x reg_max) and class outputs.
        self.neck = nn.ModuleList(Conv(c, c) for c in chans)
        self.box = nn.ModuleList(nn.Conv2d(c, 4 * REG_MAX, 1) for c in chans)
        self.cls = nn.ModuleList(nn.Conv2d(c, NC, 1) for c in chans)
        self.dfl = DFL()
        for i, (b, c) in enumerate(zip(self.box, self.cls)):  # class bias as Detect.bias_init; box bias 1.0 (theirs: 2.0)
            b.bias.data[:] = 1.0
            c.bias.data[:] = math.log(5 / NC / (640 / STRIDES[i]) ** 2)
        anchors, strides = [], []
        for s in STRIDES:  # make_anchors(feats, strides, grid_cell_offset=0.5)
            h, w_ = math.ceil(IN_H / s), math.ceil(IN_W / s)
            sy, sx = torch.meshgrid(torch.arange(h) + 0.5, torch.arange(w_) + 0.5, indexing="ij")
            anchors.append(torch.stack((sx, sy), -1).view(-1, 2))
            strides.append(torch.full((h * w_, 1), float(s)))
        self.register_buffer("anchors", torch.cat(anchors).T.contiguous())  # [2, A] grid units
        self.register_buffer("strides", torch.cat(strides).T.contiguous())  # [1, A]
        self.register_buffer("strides4", self.strides.expand(4, -1).unsqueeze(0).contiguous())  # [1, 4, A]

    def raw(self, x):
        f = self.stem(x)
        f3 = self.p3(f)
        f4 = self.p4(f3)
        f5 = self.p5(f4)
        feats = [self.neck[i](f) for i, f in enumerate((f3, f4, f5))]
        bs = x.shape[0]
        box = torch.cat([self.box[i](feats[i]).view(bs, 4 * REG_MAX, -1) for i in range(3)], -1)
        cls = torch.cat([self.cls[i](feats[i]).view(bs, NC, -1) for i in range(3)], -1)
        return box, cls

    def decode(self, box):
        d = self.dfl(box)  # [b, 4, A] ltrb distances in grid units
        # dist2bbox(xywh=True) * stride, with constant-index slices instead of
        # chunk() (whose export computes split points with Shape/Gather/Add,
        # which OpenCV 4.6 cannot load); the same numbers.
        lt, rb = d[:, 0:2], d[:, 2:4]
        x1y1, x2y2 = self.anchors.unsqueeze(0) - lt, self.anchors.unsqueeze(0) + rb
        # The stride as a full [1, 4, A] constant: OpenCV 4.6 cannot broadcast
        # a [1, A] constant over the 4 rows in Mul.
        return torch.cat(((x1y1 + x2y2) / 2, x2y2 - x1y1), 1) * self.strides4

    def forward(self, x):
        box, cls = self.raw(x)
        return torch.cat((self.decode(box), cls.sigmoid()), 1)  # Detect._inference


# --------------------------------------------------------------------------
# Loss: centre-prior assignment (FCOS-like, one level per box size), quality
# (IoU) targets for the class score, GIoU + DFL for the boxes.
# --------------------------------------------------------------------------
def box_iou_xyxy(a, b):
    lt = torch.max(a[:, :2], b[:, :2])
    rb = torch.min(a[:, 2:], b[:, 2:])
    inter = (rb - lt).clamp(min=0).prod(1)
    area_a = (a[:, 2:] - a[:, :2]).clamp(min=0).prod(1)
    area_b = (b[:, 2:] - b[:, :2]).clamp(min=0).prod(1)
    union = area_a + area_b - inter + 1e-9
    iou = inter / union
    c_lt = torch.min(a[:, :2], b[:, :2])
    c_rb = torch.max(a[:, 2:], b[:, 2:])
    c_area = (c_rb - c_lt).clamp(min=0).prod(1) + 1e-9
    return iou, iou - (c_area - union) / c_area


def assign(model, tgts):
    """Per image: (anchor indices, target boxes xyxy in input px) of the positives."""
    pts = (model.anchors * model.strides).T  # [A, 2] input px
    st = model.strides[0]
    out = []
    for t in tgts:
        if len(t) == 0:
            out.append((torch.zeros(0, dtype=torch.long), torch.zeros(0, 4)))
            continue
        size = (t[:, 2:] - t[:, :2]).max(1).values
        level_stride = torch.where(size < 48, 8.0, torch.where(size < 112, 16.0, 32.0))
        best_area = torch.full((pts.shape[0],), float("inf"))
        owner = torch.full((pts.shape[0],), -1, dtype=torch.long)
        area = (t[:, 2:] - t[:, :2]).prod(1)
        for j in range(len(t)):
            c = (t[j, :2] + t[j, 2:]) / 2
            on_level = st == level_stride[j]
            inside = (pts[:, 0] > t[j, 0]) & (pts[:, 0] < t[j, 2]) & (pts[:, 1] > t[j, 1]) & (pts[:, 1] < t[j, 3])
            near = ((pts - c).abs() < 2.5 * level_stride[j]).all(1)
            cand = on_level & inside & near
            if not cand.any():  # tiny or cut box: the nearest anchor of its level
                dist = ((pts - c) ** 2).sum(1) + (~on_level) * 1e12
                cand = torch.zeros_like(on_level)
                cand[dist.argmin()] = True
            take = cand & (area[j] < best_area)
            owner[take] = j
            best_area[take] = area[j]
        idx = torch.nonzero(owner >= 0).squeeze(1)
        out.append((idx, t[owner[idx]]))
    return out


def loss_fn(model, x, tgts):
    box_raw, cls_raw = model.raw(x)
    bs, A = x.shape[0], cls_raw.shape[-1]
    pred = model.decode(box_raw)  # [b, 4, A] xywh px
    pxyxy = torch.cat((pred[:, :2] - pred[:, 2:] / 2, pred[:, :2] + pred[:, 2:] / 2), 1)
    cls_t = torch.zeros(bs, NC, A)
    l_box, l_dfl, npos = 0.0, 0.0, 0
    anchors_px = (model.anchors * model.strides).T
    for b, (idx, tb) in enumerate(assign(model, tgts)):
        if len(idx) == 0:
            continue
        pb = pxyxy[b, :, idx].T
        iou, giou = box_iou_xyxy(pb, tb)
        cls_t[b, 0, idx] = iou.detach().clamp(0.05, 1.0)
        l_box = l_box + (1.0 - giou).sum()
        # DFL: cross entropy towards the two bins around each target distance.
        s = model.strides[0, idx].unsqueeze(1)
        a = anchors_px[idx]
        dist = torch.cat((a - tb[:, :2], tb[:, 2:] - a), 1) / s  # ltrb grid units
        dist = dist.clamp(0, REG_MAX - 1 - 0.01)
        logits = box_raw[b, :, idx].T.reshape(-1, REG_MAX)
        tl = dist.reshape(-1).floor().long()
        wr = dist.reshape(-1) - tl
        l_dfl = l_dfl + (F.cross_entropy(logits, tl, reduction="none") * (1 - wr) +
                         F.cross_entropy(logits, tl + 1, reduction="none") * wr).sum() / 4
        npos += len(idx)
    n = max(npos, 1)
    l_cls = F.binary_cross_entropy_with_logits(cls_raw, cls_t, reduction="sum") / n
    return l_cls + 2.0 * l_box / n + 0.5 * l_dfl / n, (float(l_cls), float(l_box) / n, float(l_dfl) / n)


# --------------------------------------------------------------------------
# Evaluation (quick, in input pixels): greedy NMS, IoU >= 0.5 matches.
# --------------------------------------------------------------------------
def nms(boxes, scores, thr):
    order = scores.argsort(descending=True)
    keep = []
    while len(order):
        i = order[0]
        keep.append(int(i))
        if len(order) == 1:
            break
        iou, _ = box_iou_xyxy(boxes[i].expand(len(order) - 1, 4), boxes[order[1:]])
        order = order[1:][iou < thr]
    return keep


@torch.no_grad()
def evaluate(model, depth, gray, labels, score=0.5):
    model.eval()
    tp = fp = fn = 0
    for s in range(0, len(labels), 32):
        idx = list(range(s, min(s + 32, len(labels))))
        x, tg = make_batch(depth, gray, labels, idx, [False] * len(idx))
        out = model(x)
        for b, t in enumerate(tg):
            o = out[b]
            m = o[4] >= score
            bx = o[:4, m].T
            bx = torch.cat((bx[:, :2] - bx[:, 2:] / 2, bx[:, :2] + bx[:, 2:] / 2), 1)
            k = nms(bx, o[4, m], 0.45) if len(bx) else []
            det = bx[k]
            used = set()
            for j in range(len(t)):
                if len(det) == 0:
                    break
                iou, _ = box_iou_xyxy(det, t[j].expand(len(det), 4))
                if used:
                    iou[list(used)] = 0.0
                best = int(iou.argmax())
                if iou[best] >= 0.5:
                    used.add(best)
            tp += len(used)
            fp += len(det) - len(used)
            fn += len(t) - len(used)
    model.train()
    return tp / max(tp + fp, 1), tp / max(tp + fn, 1)


def export(model, path, opset):
    """ONNX as Ultralytics exports it: input "images" [1, 2, H, W], output "output0"."""
    model.eval()
    dummy = torch.zeros(1, 2, IN_H, IN_W)
    torch.onnx.export(model, dummy, path, opset_version=opset, input_names=["images"], output_names=["output0"],
                      do_constant_folding=True)
    with torch.no_grad():
        return list(model(dummy).shape)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True, help="ONNX file to write")
    ap.add_argument("--epochs", type=int, default=7)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--limit", type=int, default=0, help="use at most this many training frames (0: all)")
    ap.add_argument("--opset", type=int, default=12)
    ap.add_argument("--time-budget-s", type=float, default=0, help="stop training after this long (0: none)")
    ap.add_argument("--export-only", metavar="PT", help="only export the weights PT (saved by a run) to --out")
    args = ap.parse_args()
    if args.export_only:
        model = TinyYolo()
        model.load_state_dict(torch.load(args.export_only))
        print(f"exported {args.out}: output {export(model, args.out, args.opset)}", flush=True)
        return

    torch.set_num_threads(args.threads)
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.use_deterministic_algorithms(True)

    t0 = time.time()
    depth, gray, labels, _ = load_split(args.data, "train", args.limit)
    vdepth, vgray, vlabels, _ = load_split(args.data, "val")
    print(f"loaded {len(labels)} train / {len(vlabels)} val frames in {time.time() - t0:.0f} s", flush=True)

    model = TinyYolo()
    nparam = sum(p.numel() for p in model.parameters())
    print(f"model: {nparam} parameters, {model.anchors.shape[1]} anchors", flush=True)
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=5e-4)
    steps_per_epoch = math.ceil(len(labels) / args.batch)
    total = steps_per_epoch * args.epochs
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=args.lr, total_steps=total, pct_start=0.1)
    rng = np.random.default_rng(args.seed)
    t_train = time.time()
    history = []
    stopped_early = False
    for ep in range(args.epochs):
        perm = rng.permutation(len(labels))
        flips = rng.random(len(labels)) < 0.5
        tot = [0.0, 0.0, 0.0]
        for s in range(0, len(perm), args.batch):
            idx = perm[s:s + args.batch]
            x, tg = make_batch(depth, gray, labels, idx, flips[s:s + args.batch])
            loss, parts = loss_fn(model, x, tg)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot = [a + b for a, b in zip(tot, parts)]
        n = steps_per_epoch
        p, r = evaluate(model, vdepth, vgray, vlabels)
        el = time.time() - t_train
        history.append({"epoch": ep + 1, "cls": tot[0] / n, "giou": tot[1] / n, "dfl": tot[2] / n,
                        "val_precision": p, "val_recall": r, "elapsed_s": el})
        print(f"epoch {ep + 1}/{args.epochs}: loss cls {tot[0] / n:.3f} giou {tot[1] / n:.3f} dfl {tot[2] / n:.3f}"
              f"  val P {p:.3f} R {r:.3f} (IoU 0.5, score 0.5)  {el:.0f} s", flush=True)
        if args.time_budget_s and el > args.time_budget_s and ep + 1 < args.epochs:
            print(f"time budget {args.time_budget_s:.0f} s reached after epoch {ep + 1}", flush=True)
            stopped_early = True
            break
    train_s = time.time() - t_train

    torch.save(model.state_dict(), os.path.splitext(args.out)[0] + ".pt")
    shape = export(model, args.out, args.opset)
    meta = {"args": vars(args), "parameters": nparam, "output_shape": shape, "train_seconds": train_s,
            "total_seconds": time.time() - t0, "torch": torch.__version__, "stopped_early": stopped_early,
            "history": history}
    with open(os.path.splitext(args.out)[0] + ".train.json", "w") as f:
        json.dump(meta, f, indent=1)
    print(f"wrote {args.out}: output {shape}, {os.path.getsize(args.out)} bytes; training {train_s:.0f} s, "
          f"total {time.time() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
