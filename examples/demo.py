"""The Python twin of scripts/demo.sh: render the stock letter "4" (confocal, 64 x 64), reconstruct it
with phasor-field RSD, LCT and f-k, and write the volumes and their PNG views into out/.

    PYTHONPATH=build/python python3 examples/demo.py [out_dir]
"""
import os
import sys

import nlos


def main(out="out"):
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    os.makedirs(out, exist_ok=True)
    cap = nlos.render(os.path.join(root, "scenes", "stock", "letter4.json"),
                      output=os.path.join(out, "letter4.h5"),
                      progress=lambda done, total, label: print(f"\r{label}: {100 * done // max(total, 1)}%",
                                                                end="", file=sys.stderr))
    print(f"\n{cap}")
    for m in ("rsd", "lct", "fk"):
        prefix = os.path.join(out, f"letter4_{m}")
        vol = nlos.recon(cap, m, output=prefix + ".h5", png=prefix)
        print(f"recon: {m}, {vol}, {vol.info['run_time_s']:.3f} s -> {prefix}.h5")
    print(f"demo: images in {out}/letter4_{{rsd,lct,fk}}_{{front,top,side,depth}}.png")


if __name__ == "__main__":
    main(*sys.argv[1:])
