#!/usr/bin/python3
"""Clearance of a replayed trajectory from the simulated world's obstacles.

For each scenario YAML (trajectory.profile replay) this loads the world's boxes and
cylinders (with their `repeat` copies) and the room bounds (the bounding box of the
quads: walls, floor, ceiling; posters/mats/doors lie flat on them, so they are covered
by the bounds), reads the replay file (TUM `t x y z qx qy qz qw` or EuRoC csv), takes
the span [replay_start_s, replay_start_s + duration_s] of it, adds replay_offset, and
prints one line per scenario:

  body   minimum clearance of the body (IMU) position to any box/cylinder (closest
         obstacle and time) and to the room bounds (closest face and time)
  cam    a rough look-ahead check: clearance of the point 0.3 m ahead of cam0 along its
         optical axis (camera z of camera.body_from_camera); < 0 means a surface is
         closer than ~0.3 m in front of the camera (it would fill the image)
  verdict OK, or BODY<0.3 / CAM<0.3

Obstacles are treated as solids (signed distances, negative = inside). The trajectory
is the raw ground truth; the simulator replays a smoothing-spline fit of it (within
~5 mm rms), so the offsets were chosen with a small margin (--margin, default 0.02 m).

--search: also print the smallest (Euclidean norm) replay_offset on a --step grid
(default 0.05 m) for which the body keeps >= 0.3 m + margin from every obstacle and
the bounds (add --search-cam to also require the look-ahead point to be clear). This
is how the offsets of configs/sim/euroc/*.yaml were chosen.

Usage: /usr/bin/python3 scripts/check_replay_clearance.py [--search] configs/sim/euroc/*.yaml
"""
import argparse
import math
import os
import sys

import numpy as np
import yaml

MIN_CLEARANCE = 0.3  # [m]
LOOK_AHEAD = 0.3  # [m]


# ----------------------------------------------------------------------------- world
class World:
    def __init__(self, path):
        with open(path) as f:
            root = yaml.safe_load(f)
        boxes, cyls, corners, box_names, cyl_names = [], [], [], [], []
        for idx, p in enumerate(root.get("primitives", [])):
            rep = p.get("repeat", {}) or {}
            count = int(rep.get("count", 1))
            step = np.array(rep.get("step", [0, 0, 0]), float)
            for k in range(count):
                sh = k * step
                t = p["type"]
                if t == "quad":
                    o = np.array(p["origin"], float) + sh
                    u, v = np.array(p["u"], float), np.array(p["v"], float)
                    corners += [o, o + u, o + v, o + u + v]
                elif t == "box":
                    c = np.array(p["center"], float) + sh
                    s = np.array(p["size"], float)
                    boxes.append((c, 0.5 * s, math.radians(float(p.get("yaw_deg", 0)))))
                    box_names.append("box#%d (%.2f,%.2f,%.2f) %gx%gx%g" % (idx, *c, *s))
                elif t == "cylinder":
                    b = np.array(p["base"], float) + sh
                    a = np.array(p["axis"], float)
                    cyls.append((b, a, float(p["radius"])))
                    cyl_names.append("cyl#%d base (%.2f,%.2f,%.2f) r %g" % (idx, *b, p["radius"]))
                # meshes are not handled (none in the EuRoC worlds)
        corners = np.array(corners)
        self.lo, self.hi = corners.min(0), corners.max(0)
        self.boxes, self.cyls = boxes, cyls
        self.names = box_names + cyl_names  # the order of obstacle_sdf's columns
        self.face_names = ["wall x-", "wall y-", "floor", "wall x+", "wall y+", "ceiling"]

    def obstacle_sdf(self, p):
        """p: (..., 3) -> (..., n_obstacles) signed distances (boxes then cylinders)."""
        out = []
        for c, h, yaw in self.boxes:
            r = p - c
            cs, sn = math.cos(yaw), math.sin(yaw)
            q = np.stack([cs * r[..., 0] + sn * r[..., 1], -sn * r[..., 0] + cs * r[..., 1],
                          r[..., 2]], -1)
            d = np.abs(q) - h
            outside = np.linalg.norm(np.maximum(d, 0), axis=-1)
            inside = np.minimum(d.max(-1), 0)
            out.append(outside + inside)
        for b, a, rad in self.cyls:
            L = np.linalg.norm(a)
            u = a / L
            r = p - b
            s = r @ u
            rho = np.linalg.norm(r - s[..., None] * u, axis=-1)
            d = np.stack([rho - rad, np.maximum(-s, s - L)], -1)
            outside = np.linalg.norm(np.maximum(d, 0), axis=-1)
            inside = np.minimum(d.max(-1), 0)
            out.append(outside + inside)
        return np.stack(out, -1)

    def bounds_sdf(self, p):
        """(..., 6) distances to the faces x-, y-, z- (floor), x+, y+, z+ (ceiling)."""
        return np.concatenate([p - self.lo, self.hi - p], -1)


# ------------------------------------------------------------------------ trajectory
def read_trajectory(path):
    """-> t [s] (from the first stamp), positions (n,3), rotations world_from_body (n,3,3)."""
    if path.endswith(".csv"):  # EuRoC: t[ns], p, q (w x y z)
        d = np.loadtxt(path, delimiter=",", comments="#")
        t, pos, qw, qxyz = d[:, 0] * 1e-9, d[:, 1:4], d[:, 4], d[:, 5:8]
    else:  # TUM: t[s] x y z qx qy qz qw
        d = np.loadtxt(path, comments="#")
        t, pos, qxyz, qw = d[:, 0], d[:, 1:4], d[:, 4:7], d[:, 7]
    x, y, z, w = qxyz[:, 0], qxyz[:, 1], qxyz[:, 2], qw
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    R = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)
    return t - t[0], pos, R


class Scenario:
    def __init__(self, path):
        self.path = path
        with open(path) as f:
            sc = yaml.safe_load(f)
        d = os.path.dirname(os.path.abspath(path))
        tr = sc["trajectory"]
        if tr.get("profile") != "replay":
            raise ValueError("not a replay scenario")
        self.world = World(os.path.normpath(os.path.join(d, sc.get("world", "worlds/corridor.yaml"))))
        self.offset = np.array(tr.get("replay_offset", [0, 0, 0]), float)
        start = float(tr.get("replay_start_s", 0))
        dur = float(sc.get("duration_s", 0))
        t, pos, R = read_trajectory(os.path.normpath(os.path.join(d, tr["replay_file"])))
        m = (t >= start) & ((t <= start + dur) if dur > 0 else True)
        self.t, self.pos, self.R = t[m] - start, pos[m], R[m]
        bfc = (sc.get("camera", {}) or {}).get("body_from_camera") or []
        if len(bfc) == 16:
            T = np.array(bfc, float).reshape(4, 4)
            R_bc, t_bc = T[:3, :3], T[:3, 3]
        else:  # default forward mount: camera z = body x (mount_xyz ignored: rough check)
            R_bc, t_bc = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], float), np.zeros(3)
        cam = self.pos + self.R @ t_bc
        axis = self.R @ R_bc[:, 2]
        self.ahead = cam + LOOK_AHEAD * axis  # before the offset

    def check(self, offset=None):
        o = self.offset if offset is None else offset
        w = self.world
        p = self.pos + o
        obs = w.obstacle_sdf(p)
        bnd = w.bounds_sdf(p)
        i_o = np.unravel_index(np.argmin(obs), obs.shape)
        i_b = np.unravel_index(np.argmin(bnd), bnd.shape)
        a = self.ahead + o
        ahead = np.concatenate([w.obstacle_sdf(a), w.bounds_sdf(a)], -1)
        i_a = np.unravel_index(np.argmin(ahead), ahead.shape)
        names = w.names + w.face_names
        return dict(
            obs=obs[i_o], obs_name=w.names[i_o[1]], obs_t=self.t[i_o[0]],
            bnd=bnd[i_b], bnd_name=w.face_names[i_b[1]], bnd_t=self.t[i_b[0]],
            cam=ahead[i_a], cam_name=names[i_a[1]], cam_t=self.t[i_a[0]],
            cam_bad_s=float(np.count_nonzero(ahead.min(-1) < 0)) / max(len(self.t), 1) *
            (self.t[-1] - self.t[0]))

    # ---------------------------------------------------------------- offset search
    def search(self, target, step, with_cam=False):
        """Smallest-norm offset on a `step` grid with body clearance >= target."""
        # Points thinned to <= 2.5 cm apart (1-Lipschitz clearance: error <= 1.25 cm).
        def thin(pts):
            keep, last = [0], pts[0]
            for i in range(1, len(pts)):
                if np.linalg.norm(pts[i] - last) > 0.025:
                    keep.append(i)
                    last = pts[i]
            keep.append(len(pts) - 1)
            return pts[keep]
        P_all = thin(self.pos)
        A_all = thin(self.ahead) if with_cam else None
        w = self.world
        lo = np.ceil((w.lo + target - self.pos.min(0)) / step) * step
        hi = np.floor((w.hi - target - self.pos.max(0)) / step) * step
        if np.any(lo > hi):
            return None

        def clearance(offs, sub=1):  # (k,3) -> (k,) min body clearance (and look-ahead >= 0)
            P, A = P_all[::sub], (A_all[::sub] if with_cam else None)
            res = np.empty(len(offs))
            for j0 in range(0, len(offs), 64):
                o = offs[j0:j0 + 64]
                q = P[None, :, :] + o[:, None, :]
                c = np.minimum(w.obstacle_sdf(q).min((1, 2)), w.bounds_sdf(q).min((1, 2)))
                if with_cam:
                    qa = A[None, :, :] + o[:, None, :]
                    ca = np.minimum(w.obstacle_sdf(qa).min((1, 2)), w.bounds_sdf(qa).min((1, 2)))
                    c = np.minimum(c, ca + target)  # look-ahead point must be outside (>= 0)
                res[j0:j0 + 64] = c
            return res

        # Coarse grid, then prune the fine grid with the Lipschitz bound.
        H = 0.4
        axes = [np.arange(lo[i], hi[i] + H, H) for i in range(3)]
        coarse = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        cc = clearance(coarse, 4)  # a subset of the points: still an upper bound
        fine_axes = [np.round(np.arange(lo[i], hi[i] + step / 2, step) / step) * step
                     for i in range(3)]
        fine = np.stack(np.meshgrid(*fine_axes, indexing="ij"), -1).reshape(-1, 3)
        idx = np.stack([np.clip(np.round((fine[:, i] - lo[i]) / H).astype(int), 0,
                                len(axes[i]) - 1) for i in range(3)], -1)
        shape = [len(a) for a in axes]
        ci = np.ravel_multi_index(idx.T, shape)
        ub = cc[ci] + np.linalg.norm(fine - coarse[ci], axis=1)
        cand = fine[ub >= target]
        cand = cand[np.argsort(np.linalg.norm(cand, axis=1), kind="stable")]
        for j0 in range(0, len(cand), 256):
            c = clearance(cand[j0:j0 + 256])
            ok = np.nonzero(c >= target)[0]
            if len(ok):
                return cand[j0 + ok[0]]
        return None

    def best(self, step):
        """Max-min fallback when nothing fits: the offset (on a `step` grid, bounds
        clearance >= 0) that maximises the minimum body clearance, and that clearance."""
        P = self.pos[::5]  # 25 ms at 200 Hz: <= ~5 cm apart for EuRoC speeds
        w = self.world
        lo = np.ceil((w.lo - P.min(0)) / step) * step
        hi = np.floor((w.hi - P.max(0)) / step) * step
        hi = np.maximum(hi, lo)

        def clearance(offs):
            res = np.empty(len(offs))
            for j0 in range(0, len(offs), 64):
                q = P[None, :, :] + offs[j0:j0 + 64, None, :]
                res[j0:j0 + 64] = np.minimum(w.obstacle_sdf(q).min((1, 2)),
                                             w.bounds_sdf(q).min((1, 2)))
            return res
        H = 0.2
        axes = [np.arange(lo[i], hi[i] + H / 2, H) for i in range(3)]
        coarse = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        cc = clearance(coarse)
        best_c = cc.max()
        # Fine grid around every coarse point that could still beat the best (Lipschitz).
        r = H * math.sqrt(3) / 2
        g = np.arange(-H / 2, H / 2 + 1e-9, step)
        local = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
        cand = (coarse[cc + r >= best_c][:, None, :] + local[None]).reshape(-1, 3)
        cand = np.unique(np.round(cand / step) * step, axis=0)
        cand = cand[np.all((cand >= lo - 1e-9) & (cand <= hi + 1e-9), axis=1)]
        fc = clearance(cand)
        i = np.lexsort((np.linalg.norm(cand, axis=1), -np.round(fc, 3)))[0]
        return cand[i], fc[i]


def fmt_off(o):
    return "[" + ", ".join("%g" % (round(float(v), 3) + 0.0) for v in o) + "]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenarios", nargs="+")
    ap.add_argument("--search", action="store_true", help="also find the smallest offset")
    ap.add_argument("--search-cam", action="store_true", help="search also needs cam >= 0")
    ap.add_argument("--margin", type=float, default=0.02, help="search margin over 0.3 m [m]")
    ap.add_argument("--step", type=float, default=0.05, help="search grid [m]")
    args = ap.parse_args()
    bad = 0
    for path in args.scenarios:
        name = os.path.splitext(os.path.basename(path))[0]
        try:
            s = Scenario(path)
        except (ValueError, KeyError) as e:
            print("%-26s skipped (%s)" % (name, e))
            continue
        r = s.check()
        verdict = []
        if min(r["obs"], r["bnd"]) < MIN_CLEARANCE:
            verdict.append("BODY<0.3")
        if r["cam"] < 0:
            verdict.append("CAM<0.3 (%.1f s)" % r["cam_bad_s"])
        bad += bool(verdict)
        line = ("%-26s off %-18s %4.0f-%3.0f s  body %6.3f m to %s @%.1fs | bounds %6.3f m %s @%.1fs"
                " | cam+0.3 %6.3f m %s @%.1fs  %s" % (
                    name, fmt_off(s.offset), s.t[0], s.t[-1], r["obs"], r["obs_name"],
                    r["obs_t"], r["bnd"], r["bnd_name"], r["bnd_t"], r["cam"], r["cam_name"],
                    r["cam_t"], " ".join(verdict) or "OK"))
        if args.search:
            o = s.search(MIN_CLEARANCE + args.margin, args.step, args.search_cam)
            if o is None:
                ob, cb = s.best(args.step)
                line += "  | smallest offset: none fits; max-min offset %s (%.3f m)" % (fmt_off(ob), cb)
            else:
                line += "  | smallest offset: " + fmt_off(o)
        print(line, flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
