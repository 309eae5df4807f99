#!/usr/bin/python3
"""Writes the project's own JACO2 (j2n6s300) description: src/sim/assets/jaco2/j2n6s300.urdf and one OBJ mesh
per link under src/sim/assets/jaco2/meshes/, built from simple primitives (cylinders, boxes, capsules).

Kinematics, limits and masses are those of shared/reference/jaco2-kinematics.md (Kinova's public description);
the shapes follow its "outer shape of each link" section. The URDF's <collision> elements use the same
primitives (boxes, cylinders, spheres: what Bullet collides stably); <visual> elements reference the meshes.
Inertias are solid-primitive formulas about the centre of mass (the reference says any plausible one will do).

Run: /usr/bin/python3 tools/sim/make_jaco_meshes.py   (rewrites the files; commit its outputs)
"""
import math
import os

PI = math.pi
ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
OUT = os.path.join(ROOT, "src", "sim", "assets", "jaco2")
SEGMENTS = 32

# ---- geometry: primitives in a link frame --------------------------------------------------------------
# ("cyl", radius, length, centre xyz, rpy): axis along the primitive's local z
# ("box", (sx, sy, sz), centre xyz, rpy)
# ("sphere", radius, centre xyz)
CAPSULE_4_5_DIR = (0.0, -0.03703, -0.06414)
_seg_len = math.sqrt(sum(c * c for c in CAPSULE_4_5_DIR))
_seg_roll = math.atan2(-CAPSULE_4_5_DIR[1], CAPSULE_4_5_DIR[2])  # rotate +z onto the wrist segment
WRIST = [
    ("cyl", 0.0315, _seg_len, tuple(c / 2 for c in CAPSULE_4_5_DIR), (_seg_roll, 0, 0)),
    ("sphere", 0.0315, (0, 0, 0)),
    ("sphere", 0.0315, CAPSULE_4_5_DIR),
]
SHAPES = {
    "link_base": [("cyl", 0.0413, 0.1568, (0, 0, 0.0784), (0, 0, 0))],
    "link_1": [("cyl", 0.0413, 0.16, (0, 0, -0.08), (0, 0, 0)),
               ("cyl", 0.0413, 0.0826, (0, 0, -0.11875), (PI / 2, 0, 0))],
    "link_2": [("cyl", 0.0413, 0.043, (0, 0, -0.0215), (0, 0, 0)),
               ("cyl", 0.0413, 0.043, (0, -0.41, -0.0215), (0, 0, 0)),
               ("box", (0.068, 0.41, 0.036), (0, -0.205, -0.0215), (0, 0, 0))],
    "link_3": [("cyl", 0.0413, 0.043, (0, 0, -0.0215), (0, 0, 0)),
               ("cyl", 0.03, 0.17, (0, 0.105, -0.0114), (PI / 2, 0, 0)),
               ("cyl", 0.0315, 0.063, (0, 0.2073, -0.0114), (PI / 2, 0, 0))],
    "link_4": WRIST,
    "link_5": WRIST,
    "link_6": [("cyl", 0.045, 0.09, (0, 0, -0.045), (0, 0, 0)),
               ("box", (0.093, 0.105, 0.031), (0, 0, -0.1055), (0, 0, 0))],
}
PROXIMAL = [("box", (0.058, 0.0265, 0.023), (0.027, -0.003, 0), (0, 0, 0))]
DISTAL = [("box", (0.053, 0.020, 0.0225), (0.0255, 0, 0), (0, 0, 0))]
for i in (1, 2, 3):
    SHAPES[f"link_finger_{i}"] = PROXIMAL
    SHAPES[f"link_finger_tip_{i}"] = DISTAL

COLORS = {"link_base": (0.18, 0.18, 0.2), "link_6": (0.22, 0.22, 0.24)}
DEFAULT_COLOR = (0.1, 0.1, 0.11)  # the JACO's carbon-fibre black
FINGER_COLOR = (0.3, 0.3, 0.32)

# ---- kinematics, limits, masses (reference file) -------------------------------------------------------
FINGER_O = [((0.00279, 0.03126, -0.11467), (-1.7047873384941834, 0.6476144647144773, 1.67317415161155)),
            ((0.02226, -0.02707, -0.11482), (-1.570796327, 0.649262481663582, -1.38614049188413)),
            ((-0.02226, -0.02707, -0.11482), (-1.570796327, 0.649262481663582, -1.75545216211587))]
# name, type, parent, child, xyz, rpy, (lower, upper) or None, velocity, effort
JOINTS = [
    ("joint_base", "fixed", "root", "link_base", (0, 0, 0), (0, 0, 0), None, 0, 0),
    ("joint_1", "continuous", "link_base", "link_1", (0, 0, 0.15675), (0, PI, 0), None, 0.6283, 40),
    ("joint_2", "revolute", "link_1", "link_2", (0, 0.0016, -0.11875), (-PI / 2, 0, PI),
     (0.8203047, 5.4628806), 0.6283, 80),
    ("joint_3", "revolute", "link_2", "link_3", (0, -0.410, 0), (0, PI, 0), (0.3316126, 5.9515727), 0.6283, 40),
    ("joint_4", "continuous", "link_3", "link_4", (0, 0.2073, -0.0114), (-PI / 2, 0, PI), None, 0.8378, 20),
    ("joint_5", "continuous", "link_4", "link_5", (0, -0.03703, -0.06414), (PI / 3, 0, PI), None, 0.8378, 20),
    ("joint_6", "continuous", "link_5", "link_6", (0, -0.03703, -0.06414), (PI / 3, 0, PI), None, 0.8378, 20),
    ("joint_end_effector", "fixed", "link_6", "end_effector", (0, 0, -0.1600), (PI, 0, PI / 2), None, 0, 0),
]
for i, (xyz, rpy) in enumerate(FINGER_O, start=1):
    JOINTS.append((f"joint_finger_{i}", "revolute", "link_6", f"link_finger_{i}", xyz, rpy, (0, 1.51), 1, 2))
    JOINTS.append((f"joint_finger_tip_{i}", "revolute", f"link_finger_{i}", f"link_finger_tip_{i}",
                   (0.044, -0.003, 0), (0, 0, 0), (0, 2), 1, 2))

MASSES = {"link_base": (0.46784, (0, 0, 0.1255)), "link_1": (0.7477, (0, -0.002, -0.0605)),
          "link_2": (0.99, (0, -0.2065, -0.01)), "link_3": (0.6763, (0, 0.081, -0.0086)),
          "link_4": (0.426367, (0, -0.037, -0.0642)), "link_5": (0.426367, (0, -0.037, -0.0642)),
          "link_6": (0.99, (0, 0, -0.06))}
for i in (1, 2, 3):
    MASSES[f"link_finger_{i}"] = (0.01, (0.022, 0, 0))
    MASSES[f"link_finger_tip_{i}"] = (0.01, (0.022, 0, 0))

# Solid primitive used for each link's inertia about its centre of mass, in the link frame (diagonal).
def cyl_inertia(m, r, h, axis):
    along, across = m * r * r / 2, m * (3 * r * r + h * h) / 12
    return tuple(along if a == axis else across for a in "xyz")

def box_inertia(m, sx, sy, sz):
    return (m * (sy * sy + sz * sz) / 12, m * (sx * sx + sz * sz) / 12, m * (sx * sx + sy * sy) / 12)

def inertia(name, m):
    if name == "link_base":
        return cyl_inertia(m, 0.0413, 0.1568, "z")
    if name == "link_1":
        return cyl_inertia(m, 0.0413, 0.16, "z")
    if name == "link_2":
        return box_inertia(m, 0.068, 0.41, 0.036)
    if name == "link_3":
        return cyl_inertia(m, 0.03, 0.2073, "y")
    if name in ("link_4", "link_5"):
        return cyl_inertia(m, 0.0315, 0.0741 + 0.063, "z")
    if name == "link_6":
        return box_inertia(m, 0.093, 0.105, 0.121)
    if name.startswith("link_finger_tip"):
        return box_inertia(m, 0.053, 0.020, 0.0225)
    return box_inertia(m, 0.058, 0.0265, 0.023)

# ---- mesh writing --------------------------------------------------------------------------------------
def rot(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    # R = Rz(y) Ry(p) Rx(r)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))

def apply(R, t, v):
    return tuple(R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2] + t[i] for i in range(3))

def turn(R, v):
    return apply(R, (0, 0, 0), v)

class Mesh:
    def __init__(self):
        self.v, self.n, self.f = [], [], []

    def tri(self, a, b, c, na, nb, nc):
        base_v, base_n = len(self.v), len(self.n)
        self.v += [a, b, c]
        self.n += [na, nb, nc]
        self.f.append(((base_v + 1, base_n + 1), (base_v + 2, base_n + 2), (base_v + 3, base_n + 3)))

    def quad(self, a, b, c, d, na, nb, nc, nd):
        self.tri(a, b, c, na, nb, nc)
        self.tri(a, c, d, na, nc, nd)

def add_cylinder(mesh, r, h, centre, rpy):
    R = rot(rpy)
    for k in range(SEGMENTS):
        a0, a1 = 2 * PI * k / SEGMENTS, 2 * PI * (k + 1) / SEGMENTS
        p = [(r * math.cos(a), r * math.sin(a)) for a in (a0, a1)]
        n0, n1 = turn(R, (math.cos(a0), math.sin(a0), 0)), turn(R, (math.cos(a1), math.sin(a1), 0))
        lo0, lo1 = apply(R, centre, (p[0][0], p[0][1], -h / 2)), apply(R, centre, (p[1][0], p[1][1], -h / 2))
        hi0, hi1 = apply(R, centre, (p[0][0], p[0][1], h / 2)), apply(R, centre, (p[1][0], p[1][1], h / 2))
        mesh.quad(lo0, lo1, hi1, hi0, n0, n1, n1, n0)
        top, bottom = apply(R, centre, (0, 0, h / 2)), apply(R, centre, (0, 0, -h / 2))
        up, down = turn(R, (0, 0, 1)), turn(R, (0, 0, -1))
        mesh.tri(top, hi0, hi1, up, up, up)
        mesh.tri(bottom, lo1, lo0, down, down, down)

def add_box(mesh, size, centre, rpy):
    R = rot(rpy)
    hx, hy, hz = (s / 2 for s in size)
    for axis in range(3):
        for sign in (-1, 1):
            n = [0, 0, 0]
            n[axis] = sign
            u, w = [(1, 2), (2, 0), (0, 1)][axis]
            corners = []
            for cu, cw in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                c = [0, 0, 0]
                c[axis], c[u], c[w] = sign, cu, cw
                corners.append(apply(R, centre, (c[0] * hx, c[1] * hy, c[2] * hz)))
            if sign < 0:
                corners.reverse()
            nn = turn(R, n)
            mesh.quad(*corners, nn, nn, nn, nn)

def add_sphere(mesh, r, centre, rings=8, segments=16):
    for i in range(rings):
        t0, t1 = PI * i / rings, PI * (i + 1) / rings
        for k in range(segments):
            a0, a1 = 2 * PI * k / segments, 2 * PI * (k + 1) / segments
            d = [(math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t))
                 for t, a in ((t0, a0), (t1, a0), (t1, a1), (t0, a1))]
            pts = [tuple(centre[j] + r * dd[j] for j in range(3)) for dd in d]
            mesh.quad(pts[0], pts[1], pts[2], pts[3], *d)

def write_obj(path, mesh, name):
    with open(path, "w") as f:
        f.write(f"# {name}: JACO2 link made of primitives by tools/sim/make_jaco_meshes.py (link frame, metres)\n")
        f.write(f"o {name}\n")
        for v in mesh.v:
            f.write("v %.6f %.6f %.6f\n" % v)
        for n in mesh.n:
            f.write("vn %.6f %.6f %.6f\n" % n)
        for tri in mesh.f:
            f.write("f " + " ".join(f"{a}//{b}" for a, b in tri) + "\n")

def build_mesh(shapes):
    mesh = Mesh()
    for s in shapes:
        if s[0] == "cyl":
            add_cylinder(mesh, s[1], s[2], s[3], s[4])
        elif s[0] == "box":
            add_box(mesh, s[1], s[2], s[3])
        else:
            add_sphere(mesh, s[1], s[2])
    return mesh

# ---- URDF writing --------------------------------------------------------------------------------------
def f3(v):
    return " ".join(repr(float(x)) for x in v)

def collision_xml(s):
    if s[0] == "cyl":
        geom, xyz, rpy = f'<cylinder radius="{s[1]}" length="{s[2]!r}"/>', s[3], s[4]
    elif s[0] == "box":
        geom, xyz, rpy = f'<box size="{f3(s[1])}"/>', s[2], s[3]
    else:
        geom, xyz, rpy = f'<sphere radius="{s[1]}"/>', s[2], (0, 0, 0)
    return (f'    <collision>\n      <origin xyz="{f3(xyz)}" rpy="{f3(rpy)}"/>\n'
            f'      <geometry>{geom}</geometry>\n    </collision>\n')

def link_xml(name):
    if name in ("root", "end_effector"):
        return f'  <link name="{name}"/>\n'
    m, com = MASSES[name]
    ixx, iyy, izz = inertia(name, m)
    color = FINGER_COLOR if "finger" in name else COLORS.get(name, DEFAULT_COLOR)
    out = [f'  <link name="{name}">\n',
           f'    <inertial>\n      <origin xyz="{f3(com)}" rpy="0 0 0"/>\n      <mass value="{m}"/>\n',
           f'      <inertia ixx="{ixx:.6e}" ixy="0" ixz="0" iyy="{iyy:.6e}" iyz="0" izz="{izz:.6e}"/>\n',
           '    </inertial>\n',
           f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
           f'      <geometry><mesh filename="meshes/{name}.obj"/></geometry>\n'
           f'      <material name="{name}_color"><color rgba="{f3(color)} 1"/></material>\n    </visual>\n']
    out += [collision_xml(s) for s in SHAPES[name]]
    out.append("  </link>\n")
    return "".join(out)

def joint_xml(j):
    name, kind, parent, child, xyz, rpy, lim, vel, eff = j
    out = [f'  <joint name="{name}" type="{kind}">\n', f'    <parent link="{parent}"/>\n',
           f'    <child link="{child}"/>\n', f'    <origin xyz="{f3(xyz)}" rpy="{f3(rpy)}"/>\n']
    if kind != "fixed":
        out.append('    <axis xyz="0 0 1"/>\n')
        lo, hi = lim if lim else (0, 0)
        bounds = f'lower="{lo!r}" upper="{hi!r}" ' if lim else ""
        out.append(f'    <limit {bounds}effort="{eff}" velocity="{vel}"/>\n')
        out.append('    <dynamics damping="0" friction="0"/>\n')
    out.append("  </joint>\n")
    return "".join(out)

def main():
    os.makedirs(os.path.join(OUT, "meshes"), exist_ok=True)
    for name, shapes in SHAPES.items():
        write_obj(os.path.join(OUT, "meshes", f"{name}.obj"), build_mesh(shapes), name)
    links = ["root"] + [j[3] for j in JOINTS]
    with open(os.path.join(OUT, "j2n6s300.urdf"), "w") as f:
        f.write('<?xml version="1.0"?>\n')
        f.write("<!-- The project's own Kinova JACO2 6-DOF 3-finger arm (j2n6s300), written by\n"
                "     tools/sim/make_jaco_meshes.py from shared/reference/jaco2-kinematics.md. Edit the script,\n"
                "     not this file. Visual meshes: meshes/*.obj (our primitives); collisions: primitives. -->\n")
        f.write('<robot name="j2n6s300">\n')
        for name in links:
            f.write(link_xml(name))
        for j in JOINTS:
            f.write(joint_xml(j))
        f.write("</robot>\n")
    print(f"wrote {OUT}/j2n6s300.urdf and {len(SHAPES)} meshes")

if __name__ == "__main__":
    main()
