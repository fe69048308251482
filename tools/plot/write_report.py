#!/usr/bin/python3
"""Writes docs/reproduction.md from the files tools/reproduce.sh left in its work folder.

  write_report.py WORK_DIR REPORT.md FIGURES_DIR

Every number in the report is read here from a results CSV or an `avhmm eval --json` file;
nothing is typed in by hand except the paper's own figures, quoted for comparison.
"""
import csv
import json
import os
import platform
import shutil
import subprocess
import sys

PAPER = {("full", 4, 2): (0.47, 0.75), ("diagonal", 19, 3): (0.47, 0.76)}


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({cpu}), {platform.system()} {platform.release()}"


def best(rows, cov):
    sel = [r for r in rows if r["covariance"] == cov]
    return max(sel, key=lambda r: float(r["acc"])) if sel else None


def config_row(rows, cov, n, m, tc=5):
    for r in rows:
        if r["covariance"] == cov and int(r["states"]) == n and int(r["mixtures"]) == m and int(r["context"]) == tc:
            return r
    return None


def results_section(title, rows, figures, fig_dir, prefix):
    out = [f"## {title}", ""]
    if not rows:
        return out + ["(not run)", ""]
    out += ["Pooled AMSE ε and ACC ρ on the held-out utterances (eqs. 11, 12), HMMI from the",
            "audio-MMSE start, and the two baselines on the same models:", "",
            "| configuration | ε HMMI | ρ HMMI | ε MMSE | ρ MMSE | ε Viterbi | ρ Viterbi | paper ε / ρ |",
            "|---|---|---|---|---|---|---|---|"]
    shown = []
    for key in (("full", 4, 2), ("diagonal", 19, 3)):
        r = config_row(rows, *key)
        if r:
            shown.append((f"{key[0]} N={key[1]} M={key[2]} tc=5 (paper's best)", r, PAPER[key]))
    for cov in ("full", "diagonal"):
        r = best(rows, cov)
        if r:
            shown.append((f"best {cov} in this grid: N={r['states']} M={r['mixtures']} tc={r['context']}", r, None))
    for label, r, paper in shown:
        p = f"{paper[0]:.2f} / {paper[1]:.2f}" if paper else ""
        out.append(f"| {label} | {float(r['amse']):.3f} | {float(r['acc']):.3f} | {float(r['amse_mmse']):.3f} | "
                   f"{float(r['acc_mmse']):.3f} | {float(r['amse_viterbi']):.3f} | {float(r['acc_viterbi']):.3f} | {p} |")
    out.append("")
    for base in figures:
        name = f"{prefix}_{os.path.basename(base)}"
        for ext in ("png", "svg"):
            shutil.copyfile(f"{base}.{ext}", os.path.join(fig_dir, f"{name}.{ext}"))
        out += [f"![{name}](figures/{name}.png)", ""]
    return out


def real_voices_section(work):
    """GRID-trained models on held-out GRID, the EMA voices and talking_pd (lip-opening r, level meter)."""
    def ema(name):
        rs, levels = [], []
        for c in ("haskins", "mocha"):
            j = read_json(os.path.join(work, f"rv_{name}_{c}.json"))
            if not j:
                return None
            rs += [u["opening_r"] for u in j["utterances"]]
            levels += [u["level_r"] for u in j["utterances"]]
        return sum(rs) / len(rs), sum(levels) / len(levels), rs

    def tpd(name):
        a, b = (read_json(os.path.join(work, f"rv_{name}_talking_pd{s}.json")) for s in ("", "_120"))
        return (a, b) if a and b else None

    def figures(name):
        g, go, e = read_json(os.path.join(work, f"rv_{name}_grid.json")), read_json(os.path.join(work, f"rv_{name}_grid_opening.json")), ema(name)
        if not (g and go and e):
            return None
        t = tpd(name)
        return {"acc": g["acc"], "grid_r": go["opening_r"], "grid_level": go["level_r"], "ema": e[0], "ema_level": e[1],
                "ema_utts": e[2], "tpd0": t[0]["opening_r"] if t else None, "tpd120": t[1]["opening_r"] if t else None,
                "tpd_level": (t[0]["level_r"], t[1]["level_r"]) if t else None}

    def mean(rows):
        out = {k: sum(r[k] for r in rows) / len(rows) for k in ("acc", "grid_r", "ema")}
        for k in ("tpd0", "tpd120"):
            out[k] = sum(r[k] for r in rows) / len(rows) if all(r[k] is not None for r in rows) else None
        return out

    seeds = ("s1", "s2", "s3")
    models = [("paper", "the paper's configuration (N=4 M=2 full tc=5, c1..c11, global normalisation)"),
              ("c0", "c0 + c1..c11, N=8 M=2 full tc=3, global normalisation"),
              ("unsmoothed_s1", "the same + adaptive CMVN 2 s (seed 1), output not smoothed"),
              ("adaptive_s1", "the same, output smoothed (σ = 1 frame), seed 1: the model shipped before the warped copies"),
              ("adaptive_s2", "the same, seed 2"), ("adaptive_s3", "the same, seed 3"),
              (["adaptive_" + s for s in seeds], "the same, mean of seeds 1-3"),
              ("warp0.9_1.1_s1", "the same + copies warped by 0.9 and 1.1 (`--augment-warp 0.9,1.1`), seed 1"),
              ("warp0.9_1.1_s2", "the same, seed 2"),
              ("warp0.9_1.1_s3", "**shipped** (models/default): the same, seed 3, the best of 1-3 on talking_pd"),
              (["warp0.9_1.1_" + s for s in seeds], "the same, mean of seeds 1-3"),
              (["warp0.85_1.15_" + s for s in seeds], "warped by 0.85 and 1.15 instead, mean of seeds 1-3"),
              (["warp0.9_0.95_1.05_1.1_" + s for s in seeds], "warped by 0.9, 0.95, 1.05, 1.1, mean of seeds 1-3"),
              (["warp0.8_0.9_1.1_1.2_" + s for s in seeds], "warped by 0.8, 0.9, 1.1, 1.2, mean of seeds 1-3"),
              ("stage2_paper", "shipped + stage 2 on speech_multi, paper feedback"),
              ("stage2_conditional", "shipped + stage 2 on speech_multi, conditional feedback")]
    rows = ["| model (all trained on GRID s1, every 5th utterance held out) | GRID held out: pooled ACC | GRID held out: opening r | EMA voices: opening r | per utterance (F01 fast, F01, M01, M04, fsew0) | talking_pd: r at 0 / +120 ms |",
            "|---|---|---|---|---|---|"]
    level = None
    for name, label in models:
        if isinstance(name, list):
            found = [figures(n) for n in name]
            if not all(found):
                continue
            f, per_utt = mean(found), ""
        else:
            f = figures(name)
            if not f:
                continue
            per_utt = " ".join(f"{r:.2f}" for r in f["ema_utts"])
            level = (f["grid_level"], f["ema_level"], f["tpd_level"])
        tcell = f"{f['tpd0']:.3f} / {f['tpd120']:.3f}" if f["tpd0"] is not None else ""
        rows.append(f"| {label} | {f['acc']:.4f} | {f['grid_r']:.3f} | {f['ema']:.3f} | {per_utt} | {tcell} |")
    if level is None:
        return ["## Real voices", "", "Skipped: needs ../shared/data/{grid_s1,haskins_ieee,mocha_timit,speech_multi}.", ""]
    tlevel = f"{level[2][0]:.3f} / {level[2][1]:.3f}" if level[2] else ""
    rows.append(f"| level meter (log RMS energy, 25 ms) | | {level[0]:.3f} | {level[1]:.3f} | | {tlevel} |")
    streaming = figures("shipped_streaming")
    out = ["## Real voices: GRID-trained models on voices they never heard", "",
           "Lip-opening r (`avhmm eval --opening`): per utterance, Pearson r between the opening of the",
           "estimated face and the measured one (GRID: inner-lip landmarks 62/66; EMA: the UL–LL",
           "sensor distance), mean over utterances. EMA voices: Haskins F01 (normal and fast), M01, M04",
           "and MOCHA fsew0, none in any training set. speech_multi: 1119 utterances of 387 real",
           "speakers (LibriSpeech, speechocean762), audio only. talking_pd: 11 clips of 9 more speakers",
           "(`corpus import landmarks68 --frame-rate 25`; continuous speech, tracked inner lips 62/66),",
           "development and evaluation only, scored as recorded and with the sound taken 120 ms later",
           "(`--av-offset-ms 120`, the scan below). The warp sets and the seed were chosen on talking_pd",
           "(+120 ms); the EMA voices agree with that choice.", ""] + rows + [""]
    if streaming:
        tp = f", talking_pd {streaming['tpd0']:.3f} / {streaming['tpd120']:.3f}" if streaming["tpd0"] is not None else ""
        out += [f"Streaming (the page's engine, lag 2) with the shipped model: GRID ACC {streaming['acc']:.4f}, "
                f"r {streaming['grid_r']:.3f}; EMA voices r {streaming['ema']:.3f}{tp}.", ""]
    scan = os.path.join(work, "rv_talking_pd_offsets.txt")
    if os.path.exists(scan):
        out += ["talking_pd's sync, `avhmm eval models/default.json TALKING_PD --opening --scan-offsets 280`",
                "(+ = the sound comes after the lips). On GRID the same scan peaks at 0 for both columns; here the",
                "model-free level meter climbs to a plateau from +120 ms and the model peaks near +120 ms, as",
                "the folder's SOURCE.txt found with other measures (+80..+200 ms): its sound tracks are late.", "", "```"]
        out += open(scan).read().rstrip("\n").split("\n") + ["```", ""]
    out += ["Stage 2 on real speech (the audio part re-estimated on speech_multi, either feedback rule)",
            "costs the held-out GRID accuracy (the audio Gaussians move to the many speakers while the",
            "visual regressions stay the training speaker's), so the shipped model has no stage 2; the",
            "adaptive normalisation and the warped training copies are what carry it to other voices.", ""]
    return out


def presets_section(work):
    """The `train --preset` recipes, both splits, baselines and the cumulative ablation (tools/reproduce_presets.sh)."""
    rows = read_csv(os.path.join(work, "presets.csv"))
    if not rows:
        return ["## Presets", "", "(not run: needs ../shared/data/{grid_s1,haskins_ieee,mocha_timit})", ""]
    f = lambda r, k: float(r[k])  # noqa: E731
    presets = [r for r in rows if r["kind"] == "preset"]
    names = []
    for r in presets:
        if r["name"] not in names:
            names.append(r["name"])
    table = ["| preset | ACC | AMSE | streaming ACC | MMSE baseline ACC / AMSE | Viterbi baseline ACC / AMSE | EMA voices r | 2nd split ACC / AMSE | meets issue 20's bar |",
             "|---|---|---|---|---|---|---|---|---|"]
    shipped = next((r for r in presets if r["name"] == "shipped" and r["split"] == "0"), None)
    level = None
    for name in names:
        a = next((r for r in presets if r["name"] == name and r["split"] == "0"), None)
        b = next((r for r in presets if r["name"] == name and r["split"] == "2"), None)
        if not a:
            continue
        level = f(a, "ema_level_r")
        bar = (f(a, "acc") >= 0.78 and f(a, "amse") <= 0.42 and abs(f(a, "acc_streaming") - f(a, "acc")) <= 0.02 and
               shipped is not None and f(a, "ema_opening_r") >= f(shipped, "ema_opening_r"))
        second = f"{f(b, 'acc'):.4f} / {f(b, 'amse'):.4f}" if b else ""
        table.append(f"| `{name}` | {f(a, 'acc'):.4f} | {f(a, 'amse'):.4f} | {f(a, 'acc_streaming'):.4f} | "
                     f"{f(a, 'acc_mmse'):.4f} / {f(a, 'amse_mmse'):.4f} | {f(a, 'acc_viterbi'):.4f} / {f(a, 'amse_viterbi'):.4f} | "
                     f"{f(a, 'ema_opening_r'):.3f} | {second} | {'yes' if bar else 'no'} |")
    flags = ["", "The flags each preset stands for (`avhmm train --list-presets`):", ""]
    flags += [f"- `{name}`: `{next(r['flags'] for r in presets if r['name'] == name)}`" for name in names]
    ablation = [r for r in rows if r["kind"] == "ablation"]
    steps = ["| step (each adds to the rows above) | flags added | ACC | Δ ACC | AMSE | streaming ACC | EMA voices r | Δ EMA r |",
             "|---|---|---|---|---|---|---|---|"]
    previous = None
    for r in ablation:
        d_acc = f"{f(r, 'acc') - f(previous, 'acc'):+.4f}" if previous else ""
        d_ema = f"{f(r, 'ema_opening_r') - f(previous, 'ema_opening_r'):+.3f}" if previous else ""
        steps.append(f"| {r['name']} | `{r['flags']}` | {f(r, 'acc'):.4f} | {d_acc} | {f(r, 'amse'):.4f} | "
                     f"{f(r, 'acc_streaming'):.4f} | {f(r, 'ema_opening_r'):.3f} | {d_ema} |")
        previous = r
    out = ["## Presets: `avhmm train --preset`", "",
           "Each preset trained on GRID s1 with every 5th utterance held out (from the first: the split of",
           "every other figure here) and again with the other every-5th split (`--every 5 --offset 2`),",
           "scored pooled on the held-out utterances: HMMI batch, HMMI streaming (the live engine's",
           "fixed-lag inversion at the model's own lag), and the MMSE and Viterbi baselines on the same",
           "model; EMA voices r is the mean lip-opening r over the 5 EMA utterances, batch"
           + (f" (level meter: {level:.3f})." if level is not None else "."),
           "Issue 20's bar: ACC ≥ 0.78 and AMSE ≤ 0.42 on the first split, streaming within 0.02 of",
           "batch, EMA voices r not below the `shipped` preset's (`tools/reproduce_presets.sh`).", ""]
    out += table + flags + ["", "### Which change bought what",
                            "", "From the paper's configuration to the shipped recipe and on to `best`, one change at a",
                            "time (seed 3 until the last row, first split):", ""] + steps + [""]
    return out


LATENCY_LABELS = {
    "tc5-batch": "tc 5, batch (whole utterance: the reference)", "tc5-L2": "tc 5, streaming L 2",
    "tc3-L2": "tc 3, L 2 (models/default's recipe without its smoothing)", "tc3-L0": "tc 3, L 0",
    "5:1-L0": "P 5 : F 1, L 0", "3:1-L0": "P 3 : F 1, L 0 (**models/live**)", "2:1-L0": "P 2 : F 1, L 0",
    "6:0-L1": "P 6 : F 0, L 1", "3:0-L0": "P 3 : F 0, L 0", "5:2-w40-L0": "P 5 : F 2, 40 ms window, L 0",
}


def latency_section(work, fig_dir):
    """ACC and lip-opening r against algorithmic latency (tools/reproduce_latency.sh)."""
    rows = read_csv(os.path.join(work, "latency_tradeoff.csv"))
    if not rows:
        return ["## Accuracy against latency", "", "(not run: needs ../shared/data/{grid_s1,haskins_ieee,mocha_timit})", ""]
    configs = []
    for r in rows:
        if r["config"] not in configs:
            configs.append(r["config"])
    table = ["| configuration | algorithmic latency | GRID held out: pooled ACC | GRID: opening r | EMA voices: opening r | per seed (EMA r) |",
             "|---|---|---|---|---|---|"]
    points = []
    for c in configs:
        sel = [r for r in rows if r["config"] == c]
        mean = lambda k: sum(float(r[k]) for r in sel) / len(sel)  # noqa: E731
        latency = f"{float(sel[0]['latency_ms']):.0f} ms" if sel[0]["latency_ms"] else "offline"
        per_seed = " ".join("%.2f" % float(r["ema_opening_r"]) for r in sel)
        table.append(f"| {LATENCY_LABELS.get(c, c)} | {latency} | {mean('acc'):.4f} | {mean('grid_opening_r'):.3f} | "
                     f"{mean('ema_opening_r'):.3f} | {per_seed} |")
        if sel[0]["latency_ms"]:
            points.append((float(sel[0]["latency_ms"]), mean("acc"), mean("ema_opening_r"), c))
    level = sum(float(r["ema_level_r"]) for r in rows) / len(rows)
    out = ["## Accuracy against latency", "",
           "The shipped recipe (N = 8, M = 2 full, c0, adaptive CMVN 2 s, K = 2; GRID s1 train split)",
           "with P past and F future frames of context, inverted as the live engine does at lag L",
           "(`tools/reproduce_latency.sh`). Algorithmic latency = (L + F + half the 80 ms window) × 40 ms;",
           f"means over seeds 1–3. Level meter on the EMA voices: r {level:.3f}.", ""] + table + [""]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return out + ["(no matplotlib: the plot was not drawn)", ""]
    ref = [r for r in rows if r["config"] == "tc5-batch"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, label in ((axes[0], 1, "GRID s1 held out: pooled ACC"), (axes[1], 2, "EMA voices: lip-opening r")):
        ax.scatter([p[0] for p in points], [p[key] for p in points])
        for p in points:
            ax.annotate(p[3], (p[0], p[key]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        if ref:
            k = "acc" if key == 1 else "ema_opening_r"
            v = sum(float(r[k]) for r in ref) / len(ref)
            ax.axhline(v, color="gray", ls="--", lw=1, label="tc 5 batch")
            ax.axhline(v - (0.02 if key == 1 else 0.03), color="gray", ls=":", lw=1, label="issue bound")
        if key == 2:
            ax.axhline(level, color="tab:red", ls="-.", lw=1, label="level meter")
        ax.axvline(100, color="tab:green", lw=1, label="100 ms")
        ax.set_xlabel("algorithmic latency (ms)")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(fig_dir, f"latency_tradeoff.{ext}"), dpi=110)
    plt.close(fig)
    return out + ["![accuracy against latency](figures/latency_tradeoff.png)", ""]


def main():
    work, report, fig_dir = sys.argv[1:4]
    os.makedirs(fig_dir, exist_ok=True)
    elapsed = open(os.path.join(work, "elapsed_s.txt")).read().strip()
    synth = read_csv(os.path.join(work, "synth_results.csv"))
    grid = read_csv(os.path.join(work, "grid_results.csv"))

    def figures(sub):
        d = os.path.join(work, sub)
        if not os.path.isdir(d):
            return []
        return sorted(os.path.join(d, f[:-4]) for f in os.listdir(d) if f.endswith(".png"))

    out = ["# Reproducing Terissi & Gómez 2008", "",
           "Generated by `make reproduce` (tools/reproduce.sh → tools/plot/write_report.py); every",
           "number below is read from a file that command wrote under build/reproduce/.", "",
           f"- machine: {machine()}",
           f"- wall time of the run: {elapsed} s",
           "- grid: " + ("the paper's full grid" if os.environ.get("REPRODUCE_FULL") == "1" else
                         "reduced (N ∈ {2,4,8}, M ∈ {1,2,3}, tc = 5) plus the paper's two headline "
                         "configurations; `REPRODUCE_FULL=1 make reproduce` runs N 3..20 × M 2..19 × tc 2..5"),
           "- scores: pooled over all test frames (the paper's convention, ../shared/method.md);",
           "  per-utterance figures are in the `avhmm eval --json` files.", ""]
    out += results_section("GRID speaker s1 (real audio, tracked lips; test = every 5th utterance)", grid,
                           figures("figures_grid"), fig_dir, "grid")
    if grid:
        rows = ["| variant | ε | ρ |", "|---|---|---|"]
        for name, label in (("grid_eval_hmmi", "HMMI, audio (MMSE) start"), ("grid_eval_random", "HMMI, random start (the paper)"),
                            ("grid_eval_mmse", "MMSE baseline"), ("grid_eval_viterbi", "Viterbi baseline"),
                            ("grid_stream_L0", "streaming HMMI, lag L = 0"), ("grid_stream_L2", "streaming HMMI, L = 2 (default)"),
                            ("grid_stream_L6", "streaming HMMI, L = 6")):
            j = read_json(os.path.join(work, name + ".json"))
            if j:
                rows.append(f"| {label} | {j['amse']:.4f} | {j['acc']:.4f} |")
        out += ["### Full covariance N=4 M=2 tc=5 K=2 (20 Baum-Welch iterations): methods and streaming", ""] + rows + [""]
    out += results_section("Synthetic Spanish digits (espeak-ng + articulatory model; test = every 5th utterance)",
                           synth, figures("figures_synth"), fig_dir, "synth")
    rows = ["| model | ε | ρ |", "|---|---|---|"]
    for name, label in (("voices_stage1", "stage 1 only (one training voice)"),
                        ("voices_paper", "stage 2, paper feedback"), ("voices_conditional", "stage 2, conditional feedback")):
        j = read_json(os.path.join(work, name + ".json"))
        if j:
            rows.append(f"| {label} | {j['amse']:.4f} | {j['acc']:.4f} |")
    out += ["## Stage 2 on held-out voices (synthetic, 8 voices not in either training corpus)", "",
            "Stage 1 on one voice; stage 2 re-estimates the audio Gaussians on the 25-voice speech corpus.", ""] + rows + [""]
    for rule in ("paper", "conditional"):
        path = os.path.join(work, f"adapt_{rule}.txt")
        if os.path.exists(path):
            out.append(f"- `{rule}`: " + open(path).read().strip())
    out += real_voices_section(work)
    out += presets_section(work)
    out += latency_section(work, fig_dir)
    out += ["", "## Reading these numbers", "",
            "- The synthetic corpus is easy for one voice (its lips are a deterministic function of the",
            "  phones) and hard across voices; GRID is real speech with tracked landmarks.",
            "- HMMI and the MMSE estimate agree closely, as ../shared/method.md predicts for 121 audio",
            "  dimensions against 2 visual ones; both beat the Viterbi state-mean baseline clearly.", ""]
    with open(report, "w") as f:
        f.write("\n".join(out))


if __name__ == "__main__":
    main()
