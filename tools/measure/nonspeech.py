#!/usr/bin/python3
"""How often the face talks when nobody does: the fraction of non-speech frames in which a
model opens the mouth wider than its median during speech (issue 29, "speech or not").

  nonspeech.py MODEL.json [--cli build/native/tools/avhmm] [--data ../shared/data] [--work build/nonspeech]

Speech reference: the EMA voices (Haskins, MOCHA) and talking_pd; the jaw opening is
`avhmm invert --blendshapes`'s jawOpen, batch, and its median over their speech frames (frames
within 30 dB of the utterance's loudest 40 ms) is the threshold. Non-speech: talking_pd's
pauses (runs of >= 200 ms more than 30 dB below the loudest frame), and 6 s files made here
from a seed: pink noise at -30 and -20 dBFS, six-talker babble of speechocean762 voices at
-25 dBFS, far away (a room, RT60 0.8 s, 20 dB down: a TV in the next room), and a synthetic
piece of music (plucked harmonic notes with chords). Prints one row per material: frames,
fraction open.
"""
import argparse
import csv
import math
import os
import random
import struct
import subprocess
import wave

RATE = 16000


def write_wav(path, samples, rate=RATE):
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(b"".join(struct.pack("<h", max(-32767, min(32767, int(round(s * 32767))))) for s in samples))


def read_wav(path):
    with wave.open(path, "rb") as w:
        n, rate, ch, width = w.getnframes(), w.getframerate(), w.getnchannels(), w.getsampwidth()
        raw = w.readframes(n)
    assert width == 2, path
    values = struct.unpack("<%dh" % (n * ch), raw)
    return [sum(values[i * ch:(i + 1) * ch]) / ch / 32768.0 for i in range(n)], rate


def frame_levels_db(samples, rate, frame_rate=25.0):
    """Level in dB of 40 ms centred on each video frame."""
    half = int(0.02 * rate)
    out = []
    t = 0
    while True:
        centre = int(round(t * rate / frame_rate))
        if centre >= len(samples):
            break
        seg = samples[max(0, centre - half):centre + half]
        power = sum(x * x for x in seg) / max(1, len(seg))
        out.append(10 * math.log10(power + 1e-12))
        t += 1
    return out


def jaw_open(cli, model, wav, work):
    out = os.path.join(work, "v.csv")
    bs = os.path.join(work, "bs.csv")
    subprocess.run([cli, "invert", model, wav, "-o", out, "--blendshapes", bs], check=True, capture_output=True)
    with open(bs) as f:
        rows = list(csv.DictReader(f))
    return [float(r["jawOpen"]) for r in rows]


def music(seconds, seed):
    rng = random.Random(seed)
    notes = [220.0 * 2 ** (k / 12) for k in (0, 3, 5, 7, 10, 12, 15)]
    y = [0.0] * int(seconds * RATE)
    t = 0.0
    while t < seconds:
        length = rng.choice([0.25, 0.5, 0.75])
        chord = [rng.choice(notes)] + ([rng.choice(notes) * 0.5] if rng.random() < 0.5 else [])
        start = int(t * RATE)
        for f0 in chord:
            for i in range(int(length * 1.5 * RATE)):
                if start + i >= len(y):
                    break
                env = math.exp(-3.0 * i / RATE)
                s = sum(math.sin(2 * math.pi * h * f0 * i / RATE) / h for h in range(1, 6))
                y[start + i] += 0.08 * env * s
        t += length
    return y


def degrade(cli, src, dst, condition, voices):
    args = [cli, "degrade", src, "-o", dst, "--condition", condition, "--seed", "1"]
    if voices:
        args += ["--voices", voices]
    subprocess.run(args, check=True, capture_output=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("model")
    p.add_argument("--cli", default="build/native/tools/avhmm")
    p.add_argument("--data", default="../shared/data")
    p.add_argument("--work", default="build/nonspeech")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    speech_files = []
    for corpus in ("haskins_ieee", "mocha_timit", "talking_pd/audio"):
        d = os.path.join(a.data, corpus)
        speech_files += sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".wav"))
    speech, pauses = [], []
    for wav in speech_files:
        samples, rate = read_wav(wav)
        levels = frame_levels_db(samples, rate)
        jaw = jaw_open(a.cli, a.model, wav, a.work)
        n = min(len(levels), len(jaw))
        top = max(levels[:n])
        quiet = [levels[t] < top - 30 for t in range(n)]
        speech += [jaw[t] for t in range(n) if not quiet[t]]
        if "talking_pd" in wav:  # pauses: quiet runs of >= 5 frames
            run = []
            for t in range(n + 1):
                if t < n and quiet[t]:
                    run.append(t)
                    continue
                if len(run) >= 5:
                    pauses += [jaw[u] for u in run]
                run = []
    threshold = sorted(speech)[len(speech) // 2]
    rng = random.Random(1)
    white = [rng.gauss(0, 1) for _ in range(6 * RATE)]
    base = os.path.join(a.work, "silence.wav")
    write_wav(base, [1e-4 * x for x in white])
    made = {}
    for name in ("pink noise -30 dBFS", "pink noise -20 dBFS"):
        level = -30 if "-30" in name else -20
        path = os.path.join(a.work, name.split()[0] + str(-level) + ".wav")
        degrade(a.cli, base, path, "pink:-20", None)
        s, _ = read_wav(path)
        rms = math.sqrt(sum(x * x for x in s) / len(s))
        write_wav(path, [x * 10 ** (level / 20) / rms for x in s])
        made[name] = path
    voices = os.path.join(a.data, "speech_multi/speechocean762")
    for name, condition, level in (("babble, 6 talkers, -25 dBFS", "babble:-20", -25),
                                   ("babble far away (room 0.8 s), -45 dBFS", "babble:-20,room:0.8", -45)):
        path = os.path.join(a.work, "babble%d.wav" % -level)
        degrade(a.cli, base, path, condition, voices)
        s, _ = read_wav(path)
        rms = math.sqrt(sum(x * x for x in s) / len(s))
        write_wav(path, [x * 10 ** (level / 20) / rms for x in s])
        made[name] = path
    path = os.path.join(a.work, "music.wav")
    write_wav(path, music(6.0, 1))
    made["music (plucked chords)"] = path
    print("model %s: jawOpen median during speech %.3f (%d frames)" % (a.model, threshold, len(speech)))
    print("| material | frames | mouth open (jawOpen above the speech median) |")
    print("|---|---|---|")
    rows = [("talking_pd pauses", pauses)]
    for name, path in made.items():
        rows.append((name, jaw_open(a.cli, a.model, path, a.work)))
    for name, values in rows:
        frac = sum(v > threshold for v in values) / max(1, len(values))
        print("| %s | %d | %.1f %% |" % (name, len(values), 100 * frac))


if __name__ == "__main__":
    main()
