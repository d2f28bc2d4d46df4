#!/usr/bin/env python3
"""Writes the development and check splits of ../shared as dataset manifests and two suites.

vosvs-ycb-robot: each object's 10 frames ranked by object share (index.tsv, largest first); a
split trains on two ranks and tests on the other 8. DAVIS blackswan: two frames train, the other
48 test. The standard split (ranks 1 and 3, frames 0 and 25) is datasets/suites/shared.json; the
"dev" splits are for choosing defaults, the "check" splits are kept aside for the final check.
Run from anywhere: python3 datasets/splits/make_splits.py
"""
import csv
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED_FROM_HERE = "../../../shared/datasets"  # datasets/splits -> ../shared/datasets
SHARED = os.path.normpath(os.path.join(HERE, SHARED_FROM_HERE))
OBJECTS = ["bn_plastic_banana", "fm_foam_brick", "gl_gelatin_box", "mg_mug", "pr_pringles_chips_can",
           "sg_sugar_box"]
DEV_RANKS = [(2, 5), (4, 7), (1, 8)]
CHECK_RANKS = [(2, 6)]
DAVIS_DEV = [(5, 30), (15, 45)]
DAVIS_CHECK = [(10, 40)]


def pair(folder, image, mask):
    return {"image": f"{SHARED_FROM_HERE}/{folder}/{image}", "mask": f"{SHARED_FROM_HERE}/{folder}/{mask}"}


def write(name, description, train, test):
    manifest = {"format": "cgpip-dataset", "version": 1, "name": name, "description": description,
                "train": train, "test": test}
    with open(os.path.join(HERE, name + ".json"), "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    return name


def vosvs(ranks_list):
    frames = {}
    with open(os.path.join(SHARED, "vosvs-ycb-robot", "index.tsv")) as f:
        for row in csv.DictReader(f, delimiter="\t"):
            frames.setdefault(row["object_dir"], []).append((float(row["fg_frac_640"]), row["frame"]))
    names = []
    for obj in OBJECTS:
        ranked = [frame for _, frame in sorted(frames[obj], key=lambda t: -t[0])]
        for a, b in ranks_list:
            train_frames = [ranked[a - 1], ranked[b - 1]]
            p = lambda fr: pair(f"vosvs-ycb-robot/{obj}", f"images/{fr}", f"masks_640x480/{fr}")
            names.append(write(f"{obj}_r{a}r{b}", f"{obj}: the frames ranked {a} and {b} by object share train, "
                               "the other 8 test", [p(x) for x in train_frames],
                               [p(x) for x in sorted(ranked) if x not in train_frames]))
    return names


def davis(pairs_list):
    names = []
    for a, b in pairs_list:
        p = lambda i: pair("davis2016-sample/blackswan", f"images/{i:05d}.jpg", f"masks/{i:05d}.png")
        names.append(write(f"davis_blackswan_{a}_{b}", f"DAVIS blackswan: frames {a} and {b} train, the other 48 test",
                           [p(a), p(b)], [p(i) for i in range(50) if i not in (a, b)]))
    return names


def suite(name, description, tasks):
    doc = {"format": "cgpip-bench-suite", "version": 1, "name": name, "description": description,
           "protocol": {"time_budget": 20, "seeds": [1, 2, 3], "threads": 2, "max_side": 320, "baselines": True},
           "tasks": [{"key": t, "dataset": f"../splits/{t}.json"} for t in tasks]}
    with open(os.path.join(HERE, "..", "suites", name + ".json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


suite("dev", "Development splits for choosing defaults: three more frame pairs per vosvs object, two more "
      "DAVIS blackswan pairs (datasets/splits)", vosvs(DEV_RANKS) + davis(DAVIS_DEV))
suite("check", "Splits kept aside for the final check of a default: one more frame pair per vosvs object "
      "and one DAVIS pair (datasets/splits)", vosvs(CHECK_RANKS) + davis(DAVIS_CHECK))
