#!/usr/bin/env python3
"""make-variants: writes damaged and displaced copies of corpus meshes, as a new user's files come, into
OUT_DIR as OBJ files (for `tools/bench-atlas/bench-atlas --stress OUT_DIR` or a loop of `radatlas atlas`
runs measured with atlas-metrics). Nothing in CI uses it.

  tools/bench-atlas-stress/make-variants.py OUT_DIR [--corpus DIR] [--meshes NAME,...]

Per mesh (default fandisk, cheese, knot1, elephant-with-holes from <corpus>/meshes):
  NAME_tiny      scaled by 1e-6            NAME_huge     scaled by 1e6
  NAME_far       moved by (1e5, -3e5, 2e5), written with 17 significant digits
  NAME_soup      every triangle on its own three vertices (nothing welded)
  NAME_wind      every 7th triangle reversed (reversed faces of a solid)
  NAME_dupwind   every 7th triangle reversed and every 11th duplicated
Every variant has the same surface as its mesh (up to the scale and the move), so the atlas figures
compare with the mesh's own. Deterministic: the same arguments write the same bytes.
"""
import argparse
import os


def read_off(path):
    lines = [l for l in open(path).read().split("\n") if l.strip() and not l.startswith("#")]
    head = lines[0].split()
    if head[0] != "OFF":
        raise SystemExit("make-variants: %s is not an OFF file" % path)
    counts, first = (head[1:], 1) if len(head) > 1 else (lines[1].split(), 2)
    nv, nf = int(counts[0]), int(counts[1])
    verts = [tuple(map(float, lines[first + i].split()[:3])) for i in range(nv)]
    tris = []
    for i in range(nf):
        a = list(map(int, lines[first + nv + i].split()))
        idx = a[1 : 1 + a[0]]
        for k in range(1, len(idx) - 1):
            tris.append((idx[0], idx[k], idx[k + 1]))
    return verts, tris


def write_obj(path, verts, tris, digits=9):
    fmt = "v %%.%dg %%.%dg %%.%dg\n" % (digits, digits, digits)
    with open(path, "w") as f:
        for v in verts:
            f.write(fmt % v)
        for a, b, c in tris:
            f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--corpus", default=os.path.join(here, "..", "..", "..", "shared", "corpus"))
    ap.add_argument("--meshes", default="fandisk,cheese,knot1,elephant-with-holes")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for name in a.meshes.split(","):
        src = os.path.join(a.corpus, "meshes", name + ".off")
        if not os.path.isfile(src):
            raise SystemExit("make-variants: no mesh %s" % src)
        V, F = read_off(src)
        out = lambda kind: os.path.join(a.out, "%s_%s.obj" % (name, kind))
        write_obj(out("tiny"), [(x * 1e-6, y * 1e-6, z * 1e-6) for x, y, z in V], F)
        write_obj(out("huge"), [(x * 1e6, y * 1e6, z * 1e6) for x, y, z in V], F)
        write_obj(out("far"), [(x + 1e5, y - 3e5, z + 2e5) for x, y, z in V], F, digits=17)
        soupV, soupF = [], []
        for t in F:
            soupV += [V[t[0]], V[t[1]], V[t[2]]]
            n = len(soupV)
            soupF.append((n - 3, n - 2, n - 1))
        write_obj(out("soup"), soupV, soupF)
        write_obj(out("wind"), V, [(a_, c, b) if i % 7 == 0 else (a_, b, c) for i, (a_, b, c) in enumerate(F)])
        dup = []
        for i, (a_, b, c) in enumerate(F):
            dup.append((a_, c, b) if i % 7 == 0 else (a_, b, c))
            if i % 11 == 0:
                dup.append((a_, b, c))
        write_obj(out("dupwind"), V, dup)
        print("make-variants: %s: 6 variants of %d triangles" % (name, len(F)))


if __name__ == "__main__":
    main()
