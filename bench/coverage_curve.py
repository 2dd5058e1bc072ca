#!/usr/bin/env python3
"""Validation ACC against minutes of training speech (docs/recordings.md#enough-data).

Reads the `train --json` reports of trainings on growing parts of one corpus' training split
(every report validated on the same sentences) and prints a Markdown table; with --svg FILE
also draws the curve of the default method's ACC, aligned and recognised phones.

  for n in 20 40 80 160 250; do
    head -n $n $G/splits/train.txt > train$n.txt
    talkhead -q train $G --split train$n.txt --validation $G/splits/validation.txt -o m$n.thm --json > m$n.json
  done
  bench/coverage_curve.py m20.json m40.json m80.json m160.json m250.json --svg curve.svg
"""
import argparse
import json


def row(path):
    j = json.load(open(path))
    scores = {(v["method"], v["labels"]): v for v in j["validation"]}
    aligned = scores[(j["default_aligned"], "aligned")]
    recognised = scores[(j["default_recognised"], "recognised")]
    c = j["coverage"]
    return {"sentences": j["sentences"], "minutes": c["minutes"], "speech": c["speech_minutes"],
            "phones": c["phones"], "visemes": c["visemes"], "method": j["default_aligned"],
            "acc": aligned["acc"], "acc_recognised": recognised["acc"],
            "open_speech": aligned.get("lips", {}).get("opening_cc_speech"), "seconds": j["seconds"]}


def svg(rows, path):
    w, h, left, bottom = 480, 300, 60, 40
    xmax = max(r["speech"] for r in rows) * 1.1
    ymin, ymax = 0.3, 0.6
    x = lambda v: left + v / xmax * (w - left - 20)
    y = lambda v: h - bottom - (v - ymin) / (ymax - ymin) * (h - bottom - 20)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{w - 10}" y2="{h - bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{h - bottom}" x2="{left}" y2="10" stroke="black"/>',
           f'<text x="{w / 2}" y="{h - 8}" text-anchor="middle">minutes of training speech</text>',
           f'<text x="14" y="{h / 2}" transform="rotate(-90 14 {h / 2})" text-anchor="middle">validation ACC</text>']
    for t in range(0, int(xmax) + 1):
        out.append(f'<text x="{x(t)}" y="{h - bottom + 15}" text-anchor="middle">{t}</text>')
    for k in range(7):
        v = ymin + k * 0.05
        out.append(f'<text x="{left - 6}" y="{y(v) + 4}" text-anchor="end">{v:.2f}</text>')
    for key, colour in (("acc", "#1f77b4"), ("acc_recognised", "#d62728")):
        points = " ".join(f"{x(r['speech']):.1f},{y(r[key]):.1f}" for r in rows)
        out.append(f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="2"/>')
        out += [f'<circle cx="{x(r["speech"]):.1f}" cy="{y(r[key]):.1f}" r="3" fill="{colour}"/>' for r in rows]
    out.append(f'<text x="{left + 10}" y="24" fill="#1f77b4">aligned phones</text>')
    out.append(f'<text x="{left + 10}" y="40" fill="#d62728">recognised phones</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("reports", nargs="+")
    p.add_argument("--svg")
    a = p.parse_args()
    rows = sorted((row(r) for r in a.reports), key=lambda r: r["speech"])
    print("| sentences | minutes | minutes of speech | phones | visemes | default | ACC | ACC recognised | open r speech |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        lips = "" if r["open_speech"] is None else f"{r['open_speech']:.3f}"
        print(f"| {r['sentences']} | {r['minutes']:.1f} | {r['speech']:.1f} | {r['phones']} | {r['visemes']} | "
              f"{r['method']} | {r['acc']:.4f} | {r['acc_recognised']:.4f} | {lips} |")
    if a.svg:
        svg(rows, a.svg)


if __name__ == "__main__":
    main()
