#!/usr/bin/env python3
"""Markdown tables for docs/renderer.md from `fovea-view --bench dof|lod --json` output.

usage: renderer_bench_tables.py DOF.json LOD.json > tables.md   (standard library only)
"""
import json
import sys


def dof_tables(d):
    out = []
    for f in d["frames"]:
        r = f["reference"]
        out.append("**%s** — %s. Focus %.2f m, aperture %.3f m; reference %d samples (%s, last doubling FLIP %.4f), "
                   "%.0f ms total (%.0f ms/sample).\n"
                   % (f["name"], f["what"], f["focus_m"], f["aperture_m"], r["samples"],
                      "converged" if r["converged"] else "NOT converged", r["last_doubling_flip"], r["ms_total"],
                      r["ms_per_sample"]))
        out.append("| method | median ms (p25–p75) | FLIP | FLIP fovea | 1−SSIM | 1−SSIM fovea | tiles blurred |")
        out.append("|---|---|---|---|---|---|---|")
        for m in f["methods"]:
            tiles = ("%d/%d%s" % (m["tiles_blurred"], m["tiles_total"], "" if m["near_pass"] else ", no near pass")
                     if "tiles_total" in m else "")
            out.append("| %s | %.1f (%.1f–%.1f) | %.4f | %.4f | %.4f | %.4f | %s |"
                       % (m["name"], m["ms_median"], m["ms_p25"], m["ms_p75"], m["flip"], m["fovea_flip"],
                          m["one_minus_ssim"], m["fovea_one_minus_ssim"], tiles))
        out.append("")
    return "\n".join(out)


def dof_summary(d):
    s = d["summary"]
    out = ["| method (mean over frames) | median ms | FLIP | FLIP fovea | 1−SSIM | 1−SSIM fovea |", "|---|---|---|---|---|---|"]
    for name, v in s["mean_over_frames"].items():
        out.append("| %s | %.1f | %.4f | %.4f | %.4f | %.4f |" % (name, v["ms_median"], v["flip"], v["fovea_flip"],
                                                             v["one_minus_ssim"], v["fovea_one_minus_ssim"]))
    out += ["", "| seed variant vs gather_49tap | cost ratio | FLIP ratio | foveal FLIP ratio |", "|---|---|---|---|"]
    for name, v in s["seed_vs_gather49"].items():
        out.append("| %s | %.2f | %.2f | %.2f |" % (name, v["cost_ratio"], v["flip_ratio"], v["fovea_flip_ratio"]))
    out += ["", "| frame | tile+near skipping speed-up (seed_k8) | FLIP change |", "|---|---|---|"]
    for name, v in s["tile_skip_k8"].items():
        out.append("| %s | %.2f× | %+.5f |" % (name, v["speedup"], v["flip_delta"]))
    return "\n".join(out)


def lod_table(d):
    out = ["| mode | triangles (mean) | median ms (p25–p75) | max error fovea, px | max error periphery, px |",
           "|---|---|---|---|---|"]
    for m in d["modes"]:
        out.append("| %s | %d | %.1f (%.1f–%.1f) | %.3f | %.3f |"
                   % (m["name"], m["triangles_mean"], m["ms_median"], m["ms_p25"], m["ms_p75"],
                      m["max_error_fovea_px"], m["max_error_periphery_px"]))
    s = d["summary"]
    out.append("")
    out.append("Triangle reduction vs full: distance %.1f×, gaze %.1f× (strict: %.1f×); gaze draw time %.2f of full; "
               "max foveal error (gaze) %.3f px."
               % (s["triangle_reduction_distance"], s["triangle_reduction_gaze"], s["triangle_reduction_gaze_strict"],
                  s["time_ratio_gaze_vs_full"], s["gaze_max_fovea_error_px"]))
    return "\n".join(out)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        dof = json.load(f)
    with open(sys.argv[2]) as f:
        lod = json.load(f)
    print(dof_summary(dof))
    print()
    print(dof_tables(dof))
    print(lod_table(lod))


if __name__ == "__main__":
    main()
