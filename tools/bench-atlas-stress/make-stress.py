#!/usr/bin/env python3
"""make-stress: writes the atlas stress set (issue 9) as OBJ files into OUT_DIR. Nothing in CI uses it.

  tools/bench-atlas-stress/make-stress.py OUT_DIR [--corpus DIR] [--big-triangles N]

Long thin parts (made here): long_box (40 x 1 x 0.6 box, 160 segments along), long_pipe (radius
0.5, length 30), twisted_blade (a twisted, cambered blade, both faces: 2 charts, 16k triangles),
rail (an I-beam profile 60 long). Assemblies of small parts: bolts_3000 (3000 small boxes and
hexagonal prisms of sizes over two decades, 36k triangles), specks_10000 (10000 tetrahedra, 40k
triangles). Assemblies of corpus copies (with --corpus, default ../shared/corpus): assembly_1m
(copies of the corpus meshes on a grid until --big-triangles, default 1,000,000), assembly_400k.
Deterministic: the same arguments write the same bytes.
"""
import argparse, math, os, random

class Obj:
    def __init__(self, path):
        self.f = open(path, "w")
        self.nv = 0
        self.nt = 0

    def mesh(self, verts, tris):
        w = self.f.write
        for v in verts:
            w("v %.6f %.6f %.6f\n" % v)
        for t in tris:
            w("f %d %d %d\n" % (t[0] + 1 + self.nv, t[1] + 1 + self.nv, t[2] + 1 + self.nv))
        self.nv += len(verts)
        self.nt += len(tris)

    def close(self):
        self.f.close()
        return self.nt

def grid(nu, nv, f, wrap_u=False):
    cols = nu if wrap_u else nu + 1
    verts = [f(i / nu, j / nv) for j in range(nv + 1) for i in range(cols)]
    idx = lambda i, j: j * cols + (i % nu if wrap_u else i)
    tris = []
    for j in range(nv):
        for i in range(nu):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            tris += [(a, b, c), (a, c, d)]
    return verts, tris

def box(o, s, seg=(1, 1, 1)):
    """Axis box at o with size s, faces subdivided seg[axis] times along each axis."""
    verts, tris = [], []
    def face(origin, du, dv, nu, nv):
        v, t = grid(nu, nv, lambda u, w: tuple(origin[k] + u * du[k] + w * dv[k] for k in range(3)))
        base = len(verts)
        verts.extend(v)
        tris.extend((a + base, b + base, c + base) for a, b, c in t)
    x, y, z = o
    sx, sy, sz = s
    nx, ny, nz = seg
    face((x, y, z), (0, sy, 0), (sx, 0, 0), ny, nx)              # bottom (z-)
    face((x, y, z + sz), (sx, 0, 0), (0, sy, 0), nx, ny)         # top
    face((x, y, z), (sx, 0, 0), (0, 0, sz), nx, nz)              # y-
    face((x, y + sy, z), (0, 0, sz), (sx, 0, 0), nz, nx)         # y+
    face((x, y, z), (0, 0, sz), (0, sy, 0), nz, ny)              # x-
    face((x + sx, y, z), (0, sy, 0), (0, 0, sz), ny, nz)         # x+
    return verts, tris

def prism(o, r, h, n):
    cx, cy, cz = o
    verts = [(cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n), cz + zz)
             for zz in (0.0, h) for k in range(n)]
    verts += [(cx, cy, cz), (cx, cy, cz + h)]
    tris = []
    for k in range(n):
        a, b = k, (k + 1) % n
        tris += [(a, b, n + b), (a, n + b, n + a), (2 * n, b, a), (2 * n + 1, n + a, n + b)]
    return verts, tris

def long_parts(out):
    made = {}
    o = Obj(os.path.join(out, "long_box.obj"))
    o.mesh(*box((0, 0, 0), (40, 1, 0.6), (160, 4, 3)))
    made["long_box"] = o.close()
    o = Obj(os.path.join(out, "long_pipe.obj"))
    o.mesh(*grid(24, 240, lambda u, v: (0.5 * math.cos(2 * math.pi * u), 0.5 * math.sin(2 * math.pi * u), 30 * v), True))
    made["long_pipe"] = o.close()
    # A blade: chord 1, span 8, camber 0.08, thickness 0.05 at mid-chord, twisted by 50 degrees.
    def blade(side):
        def f(u, v):
            x = u
            t = 0.05 * 4 * u * (1 - u) * side
            y = 0.08 * math.sin(math.pi * u) + t
            z = 8 * v
            a = math.radians(50) * v
            return (x * math.cos(a) - y * math.sin(a), x * math.sin(a) + y * math.cos(a), z)
        return f
    o = Obj(os.path.join(out, "twisted_blade.obj"))
    v, t = grid(40, 100, blade(1))
    o.mesh(v, t)
    v, t = grid(40, 100, blade(-1))
    o.mesh(v, [(a, c, b) for a, b, c in t])
    made["twisted_blade"] = o.close()
    o = Obj(os.path.join(out, "rail.obj"))
    for b in [((0, 0, 0), (60, 1, 0.15)), ((0, 0.45, 0.15), (60, 0.1, 0.7)), ((0, 0, 0.85), (60, 1, 0.15))]:
        o.mesh(*box(b[0], b[1], (240, 4, 2)))
    made["rail"] = o.close()
    return made

def small_parts(out):
    made = {}
    rng = random.Random(9)
    o = Obj(os.path.join(out, "bolts_3000.obj"))
    for i in range(3000):
        p = (rng.uniform(0, 40), rng.uniform(0, 10), rng.uniform(0, 4))
        s = math.exp(rng.uniform(math.log(0.01), math.log(1.0)))
        if i % 2:
            o.mesh(*box(p, (s, s * rng.uniform(0.5, 2), s * rng.uniform(0.2, 1))))
        else:
            o.mesh(*prism(p, s * 0.5, s * rng.uniform(0.3, 3), 6))
    made["bolts_3000"] = o.close()
    o = Obj(os.path.join(out, "specks_10000.obj"))
    for i in range(10000):
        p = (rng.uniform(0, 20), rng.uniform(0, 20), rng.uniform(0, 2))
        s = math.exp(rng.uniform(math.log(0.002), math.log(0.2)))
        v = [p, (p[0] + s, p[1], p[2]), (p[0], p[1] + s, p[2]), (p[0], p[1], p[2] + s)]
        o.mesh(v, [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])
    made["specks_10000"] = o.close()
    return made

def read_mesh(path):
    verts, tris = [], []
    with open(path) as f:
        if path.endswith(".off"):
            lines = [l for l in (x.strip() for x in f) if l and not l.startswith("#")]
            head = lines[0]
            k = 1
            if head.upper() == "OFF":
                nv, nf = map(int, lines[1].split()[:2])
                k = 2
            else:
                nv, nf = map(int, head[3:].split()[:2])
            for l in lines[k:k + nv]:
                verts.append(tuple(map(float, l.split()[:3])))
            for l in lines[k + nv:k + nv + nf]:
                p = list(map(int, l.split()))
                n = p[0]
                for j in range(1, n - 1):
                    tris.append((p[1], p[1 + j], p[2 + j]))
        else:
            for l in f:
                if l.startswith("v "):
                    verts.append(tuple(map(float, l.split()[1:4])))
                elif l.startswith("f "):
                    idx = [int(x.split("/")[0]) for x in l.split()[1:]]
                    idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                    for j in range(1, len(idx) - 1):
                        tris.append((idx[0], idx[j], idx[j + 1]))
    return verts, tris

def assemblies(out, corpus, big):
    made = {}
    meshes = []
    md = os.path.join(corpus, "meshes")
    for name in sorted(os.listdir(md)):
        if name.endswith(".off"):
            v, t = read_mesh(os.path.join(md, name))
            lo = [min(p[k] for p in v) for k in range(3)]
            hi = [max(p[k] for p in v) for k in range(3)]
            d = max(hi[k] - lo[k] for k in range(3)) or 1.0
            # Each copy scaled to a 1 m box: parts of one machine.
            meshes.append((name, [tuple((p[k] - lo[k]) / d for k in range(3)) for p in v], t))
    for target, name in [(big, "assembly_1m"), (400000, "assembly_400k")]:
        o = Obj(os.path.join(out, name + ".obj"))
        i = 0
        while o.nt < target:
            _, v, t = meshes[i % len(meshes)]
            off = ((i % 8) * 1.2, ((i // 8) % 8) * 1.2, (i // 64) * 1.2)
            o.mesh([(p[0] + off[0], p[1] + off[1], p[2] + off[2]) for p in v], t)
            i += 1
        made[name] = o.close()
    return made

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(root), "shared", "corpus"))
    ap.add_argument("--big-triangles", type=int, default=1000000)
    ap.add_argument("--no-assemblies", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    made = long_parts(a.out)
    made.update(small_parts(a.out))
    if not a.no_assemblies:
        made.update(assemblies(a.out, a.corpus, a.big_triangles))
    for k, v in made.items():
        print("%-16s %8d triangles" % (k, v))

if __name__ == "__main__":
    main()
