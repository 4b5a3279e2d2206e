#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""train_model_smoke: a tiny training run, then balanceenc loads the model it wrote.

1. tools/train-model --out MODEL (48x32, volume size 16, 2 poses): exits 0 and
   writes MODEL (the tool reads it back itself and compares predictions).
2. balanceenc model=MODEL encodes a few volraysrc frames under its controller
   (the error model is loaded in start(); a file it cannot read is an element
   error): the pipeline reaches EOS, and the debug log names MODEL as the model
   in use.
3. The same with MODEL cut by one byte fails with "Cannot load the error model":
   step 2 really read the file.
4. train-model --model MODEL evaluates it (no fit, no file written) and prints the
   per-size and quantization-floor tables (levels 4..7 per source) with finite
   ratios; --model of the cut file exits 1.

Usage: smoke_test.py TRAIN_MODEL_EXE GST_LAUNCH OUT_DIR
"""
import os
import subprocess
import sys


def launch(gst_launch, model, env):
    cmd = [gst_launch, "-q", "volraysrc", "dataset-size=16", "num-buffers=4", "frame-time=0", "!",
           "video/x-raw,format=RGBA,width=48,height=32,framerate=30/1", "!",
           "balanceenc", f"model={model}", "!", "balancedec", "!", "fakesink"]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)


def main():
    train, gst_launch, out_dir = sys.argv[1:4]
    os.makedirs(out_dir, exist_ok=True)
    model = os.path.join(out_dir, "smoke-model.bin")
    if os.path.exists(model):
        os.unlink(model)
    r = subprocess.run([train, "--out", model, "--size", "48x32", "--volume-size", "16", "--poses", "2"],
                       capture_output=True, text=True, timeout=600)
    sys.stdout.write(r.stdout[-2000:])
    if r.returncode != 0:
        print(f"FAIL: train-model exited {r.returncode}\n{r.stderr[-3000:]}")
        return 1
    if not os.path.exists(model):
        print("FAIL: no model file written")
        return 1
    print(f"model: {model}, {os.path.getsize(model)} bytes")

    env = dict(os.environ)
    env["GST_DEBUG"] = "*:1,balanceenc:5"
    env["GST_DEBUG_NO_COLOR"] = "1"
    r = launch(gst_launch, model, env)
    log = r.stdout + r.stderr
    if r.returncode != 0:
        print(f"FAIL: balanceenc with the trained model: exit {r.returncode}\n{log[-3000:]}")
        return 1
    if f"error model {model}" not in log:
        print(f"FAIL: balanceenc did not report loading {model}\n{log[-3000:]}")
        return 1
    print("balanceenc loaded the trained model and encoded 4 frames")

    cut = os.path.join(out_dir, "smoke-model-cut.bin")
    with open(model, "rb") as f:
        data = f.read()
    with open(cut, "wb") as f:
        f.write(data[:-1])
    env["GST_DEBUG"] = "*:1"
    r = launch(gst_launch, cut, env)
    log = r.stdout + r.stderr
    if r.returncode == 0 or "Cannot load the error model" not in log:
        print(f"FAIL: a truncated model was not refused (exit {r.returncode})\n{log[-3000:]}")
        return 1
    print("a model cut by one byte is refused: the file is what balanceenc reads")

    evaluate = [train, "--size", "48x32", "--volume-size", "16", "--poses", "2", "--out",
                os.path.join(out_dir, "not-written.bin")]
    r = subprocess.run(evaluate + ["--model", model], capture_output=True, text=True, timeout=600)
    floor = [line for line in r.stdout.splitlines() if line.startswith("| 48x32 | ") and line.count("|") == 10]
    if r.returncode != 0 or "## The quantization floor" not in r.stdout or not floor or len(floor) % 4:
        print(f"FAIL: train-model --model: exit {r.returncode}, {len(floor)} floor rows\n"
              f"{r.stdout[-3000:]}{r.stderr[-2000:]}")
        return 1
    ratios = [float(v) for line in floor for v in line.split("|")[4:10]]
    if not all(0.0 < v < 100.0 for v in ratios):
        print(f"FAIL: floor ratios not finite and positive: {ratios}")
        return 1
    if os.path.exists(os.path.join(out_dir, "not-written.bin")):
        print("FAIL: train-model --model wrote a model file")
        return 1
    r = subprocess.run(evaluate + ["--model", cut], capture_output=True, text=True, timeout=120)
    if r.returncode != 1 or "train-model:" not in r.stderr:
        print(f"FAIL: train-model --model of a cut file: exit {r.returncode}\n{r.stderr[-2000:]}")
        return 1
    print(f"train-model --model evaluates the model: {len(floor)} floor rows, ratios {min(ratios):.3f}..{max(ratios):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
